// Tests of identify_frf (THEORY.md sections 4-5): every model noise-free, the band (given or
// automatic), refusals, warnings, physical parameters, the shared FRF cases and the real
// FRF records of ${SDOFID_SHARED_DIR}/real_records (README.md there).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "nlohmann/json.hpp"
#include "sdofid/model/crlb.hpp"
#include "sdofid/io/frf.hpp"
#include "sdofid/estimators/half_power.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/model/simulate.hpp"

namespace sdofid {
namespace {

namespace fs = std::filesystem;
using Complex = std::complex<double>;
using ::testing::HasSubstr;

const fs::path kShared = SDOFID_SHARED_DIR;

constexpr FrfModel kAllModels[] = {
    FrfModel::kReceptance,       FrfModel::kMobility,         FrfModel::kAccelerance,
    FrfModel::kBaseRelative,     FrfModel::kTransmissibility, FrfModel::kEccentricMass,
    FrfModel::kTransmittedForce, FrfModel::kSeismometer,      FrfModel::kAccelerometer,
};

// gain * shape on lines df apart over [lo, hi].
FrfRecord make_record(FrfModel model, double fn, double zeta, double lo, double hi, double df,
                      Complex gain = 2.5) {
  FrfRecord r;
  r.source = "synthetic";
  r.name = "H";
  for (double f = lo; f <= hi; f += df) {
    r.frequency_hz.push_back(f);
    r.response.push_back(gain * frf_shape(model, f / fn, zeta));
  }
  return r;
}

const Estimate* find(const Identification& id, const std::string& method) {
  for (const Estimate& e : id.estimates)
    if (e.method == method) return &e;
  return nullptr;
}

bool has_warning(const Identification& id, const std::string& text) {
  for (const std::string& w : id.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

TEST(IdentifyFrf, NoiseFreeEveryModel) {
  for (FrfModel m : kAllModels) {
    for (double z : {0.002, 0.05, 0.2}) {
      const double fn = 64.0;
      const double df = 2 * z * fn / 20.0;  // 20 lines per half-power band
      const FrfRecord rec =
          make_record(m, fn, z, std::max(df, fn * (1 - 40 * z)), fn * (1 + 40 * z), df);
      IdentifyOptions o;
      o.model = m;
      auto id = identify_frf(rec, o);
      ASSERT_TRUE(id.has_value()) << to_string(m) << " " << z << ": " << id.error().message;
      EXPECT_EQ(id->kind, "frf");
      EXPECT_EQ(id->model, to_string(m));
      EXPECT_EQ(id->samples, rec.size());
      EXPECT_GE(id->samples_used, 31u);
      ASSERT_TRUE(id->band.has_value());
      EXPECT_LT(id->band->low_hz, fn);
      EXPECT_GT(id->band->high_hz, fn);
      EXPECT_EQ(id->recommended.method, "frf_fit");
      EXPECT_NEAR(id->recommended.natural_frequency_hz, fn, 1e-6 * fn) << to_string(m) << " " << z;
      EXPECT_NEAR(id->recommended.damping_ratio, z, 1e-6 * z) << to_string(m) << " " << z;
      EXPECT_TRUE(id->fit.converged);
      EXPECT_GT(id->fit.r_squared, 1 - 1e-12);
      ASSERT_EQ(id->estimates.size(), 4u);
      EXPECT_EQ(id->estimates[0].method, "peak_pick");
      EXPECT_EQ(id->estimates[1].method, "half_power");
      EXPECT_EQ(id->estimates[2].method, "half_power_exact");
      EXPECT_EQ(id->estimates[3].method, "frf_fit");
      // The exact half-power inversion, to the interpolation's tolerance on dense lines.
      const Estimate* exact = find(*id, "half_power_exact");
      const double tol =
          m == FrfModel::kTransmissibility || m == FrfModel::kTransmittedForce ? 3e-4 : 1e-6;
      EXPECT_NEAR(exact->damping_ratio, z, tol * z) << to_string(m) << " " << z;
      EXPECT_NEAR(exact->natural_frequency_hz, fn, tol * z * fn) << to_string(m) << " " << z;
      EXPECT_TRUE(exact->valid);
      // eq. 105 (with f_n ~= f_peak) is the approximation: up to +35 % at zeta = 0.2.
      EXPECT_NEAR(find(*id, "half_power")->damping_ratio, z, (z < 0.1 ? 0.03 : 0.4) * z);
      EXPECT_NEAR(find(*id, "peak_pick")->natural_frequency_hz, fn * peak_frequency_ratio(m, z),
                  1e-4 * fn)
          << to_string(m);
      EXPECT_TRUE(id->warnings.empty()) << to_string(m) << " " << z << ": " << id->warnings[0];
      EXPECT_THAT(id->report, HasSubstr("f_n = "));
    }
  }
}

TEST(IdentifyFrf, GivenBandAndAutomaticBandWithTwoModes) {
  FrfRecord rec;
  for (double f = 0.5; f <= 60.0; f += 0.05) {
    rec.frequency_hz.push_back(f);
    rec.response.push_back(4.0 * frf_shape(FrfModel::kReceptance, f / 10.0, 0.02) +
                           0.5 * frf_shape(FrfModel::kReceptance, f / 30.0, 0.01));
  }
  IdentifyOptions o;
  o.band = Band{20.0, 40.0};
  auto id = identify_frf(rec, o);
  ASSERT_TRUE(id.has_value()) << id.error().message;
  EXPECT_NEAR(id->recommended.natural_frequency_hz, 30.0, 0.01);
  EXPECT_NEAR(id->recommended.damping_ratio, 0.01, 0.0005);
  ASSERT_TRUE(id->band.has_value());
  EXPECT_EQ(id->band->low_hz, 20.0);
  EXPECT_EQ(id->band->high_hz, 40.0);
  std::size_t inside = 0;
  for (double f : rec.frequency_hz) inside += f >= 20.0 && f <= 40.0;
  EXPECT_EQ(id->samples_used, inside);

  // Automatic: the dominant mode at 10 Hz, its band stopping short of the 30 Hz mode.
  auto automatic = identify_frf(rec, {});
  ASSERT_TRUE(automatic.has_value()) << automatic.error().message;
  EXPECT_NEAR(automatic->recommended.natural_frequency_hz, 10.0, 0.01);
  EXPECT_NEAR(automatic->recommended.damping_ratio, 0.02, 0.001);
  ASSERT_TRUE(automatic->band.has_value());
  EXPECT_LT(automatic->band->low_hz, 10.0 * (1 - 4 * 0.02));
  EXPECT_GT(automatic->band->high_hz, 10.0 * (1 + 4 * 0.02));
  EXPECT_LT(automatic->band->high_hz, 30.0);
}

TEST(IdentifyFrf, Refusals) {
  auto refused = [](const FrfRecord& rec, const IdentifyOptions& o, const std::string& text) {
    auto id = identify_frf(rec, o);
    ASSERT_FALSE(id.has_value()) << text;
    EXPECT_EQ(id.error().code, ErrorCode::kNotIdentifiable) << id.error().message;
    EXPECT_THAT(id.error().message, HasSubstr(text));
  };
  FrfRecord flat;
  for (int j = 1; j <= 100; ++j) {
    flat.frequency_hz.push_back(j);
    flat.response.emplace_back(1.0, 0.0);
  }
  refused(flat, {}, "flat");

  // No resonance: |H| falls monotonically.
  FrfRecord falling = flat;
  for (std::size_t j = 0; j < falling.size(); ++j)
    falling.response[j] = 1.0 / Complex(1.0, falling.frequency_hz[j] / 10.0);
  refused(falling, {}, "no peak");

  // Flat with a little noise: local maxima but no resonance.
  FrfRecord noisy = flat;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01;
  for (Complex& h : noisy.response) h += Complex(0.02 * n01(rng), 0.02 * n01(rng));
  refused(noisy, {}, "no resonance");
  // Louder noise, whose highest lines stand well above their neighbours: the fit decides.
  FrfRecord loud = flat;
  for (Complex& h : loud.response) h += Complex(0.3 * n01(rng), 0.3 * n01(rng));
  refused(loud, {}, "no resonance");

  // A band on the flank of a resonance holds no peak; a band of 5 lines is too short.
  const FrfRecord rec = make_record(FrfModel::kReceptance, 10.0, 0.02, 1.0, 20.0, 0.05);
  IdentifyOptions o;
  o.band = Band{5.0, 8.0};
  refused(rec, o, "no peak");
  o.band = Band{9.9, 10.1};
  refused(rec, o, "at least 7");

  o.band = Band{12.0, 8.0};
  auto bad_band = identify_frf(rec, o);
  ASSERT_FALSE(bad_band.has_value());
  EXPECT_EQ(bad_band.error().code, ErrorCode::kInvalidArgument);

  auto empty = identify_frf(FrfRecord{}, {});
  ASSERT_FALSE(empty.has_value());
  EXPECT_EQ(empty.error().code, ErrorCode::kMalformedInput);

  FrfRecord backwards = rec;
  std::swap(backwards.frequency_hz[3], backwards.frequency_hz[4]);
  EXPECT_EQ(identify_frf(backwards, {}).error().code, ErrorCode::kMalformedInput);
}

// At 10 dB SNR (peak |H| 3.2 noise std) no single line stands out, but 160 lines hold the
// resonance: it is identified every time, near the Cramer-Rao bound, with honest errors.
TEST(IdentifyFrf, LowSnrManyLinesIsIdentifiedNearTheBound) {
  FrfSimulation sim;
  sim.natural_frequency_hz = 10.0;
  sim.damping_ratio = 0.05;
  sim.min_frequency_hz = 10.0 * (1 - 8 * 0.05);
  sim.max_frequency_hz = 10.0 * (1 + 8 * 0.05);
  sim.lines = 161;
  double peak = 0.0;
  for (std::size_t j = 0; j < sim.lines; ++j) {
    const double f =
        sim.min_frequency_hz + j * (sim.max_frequency_hz - sim.min_frequency_hz) / 160.0;
    peak = std::max(peak, std::abs(frf_shape(sim.model, f / 10.0, 0.05)));
  }
  sim.noise_std = peak / std::pow(10.0, 10.0 / 20.0);
  const CrlbResult bound = crlb_frf(frf_crlb_input(sim));
  const int reps = 60;
  int identified = 0, covered_fn = 0, covered_zeta = 0;
  double ss_fn = 0.0, ss_zeta = 0.0;
  for (int k = 0; k < reps; ++k) {
    sim.seed = 1000 + static_cast<std::uint64_t>(k);
    auto id = identify_frf(simulate_frf(sim), {});
    if (!id) continue;
    ++identified;
    const Estimate& e = id->recommended;
    const double ef = e.natural_frequency_hz - 10.0, ez = e.damping_ratio - 0.05;
    ss_fn += ef * ef;
    ss_zeta += ez * ez;
    covered_fn += std::abs(ef) <= 1.96 * e.natural_frequency_hz_std;
    covered_zeta += std::abs(ez) <= 1.96 * e.damping_ratio_std;
  }
  EXPECT_EQ(identified, reps);
  ASSERT_GT(identified, 0);
  EXPECT_LT(std::sqrt(ss_fn / identified) / bound.std_fn_hz, 1.5);
  EXPECT_LT(std::sqrt(ss_zeta / identified) / bound.std_zeta, 1.5);
  EXPECT_GE(covered_fn, identified * 85 / 100);
  EXPECT_GE(covered_zeta, identified * 85 / 100);
}

// Identifies `tables` broad peaks at 10 dB SNR (zeta = 0.2 over [0.05, 2.6] f_n, 161 lines,
// about 25 in the half-power band), seeds from first_seed on.
struct BroadPeakCounts {
  int wrong = 0;  // beyond 10 bounds of the truth
  int refused = 0;
  int second_look = 0;  // identified with the band chosen past a noise spike
};
BroadPeakCounts identify_broad_peaks_at_10db(FrfModel model, std::uint64_t first_seed, int tables) {
  FrfSimulation sim;
  sim.natural_frequency_hz = 10.0;
  sim.damping_ratio = 0.2;
  sim.model = model;
  sim.min_frequency_hz = 0.5;
  sim.max_frequency_hz = 26.0;
  sim.lines = 161;
  double peak = 0.0;
  for (const auto& h : simulate_frf(sim).response) peak = std::max(peak, std::abs(h));
  sim.noise_std = peak * std::pow(10.0, -10.0 / 20.0);
  const CrlbResult bound = crlb_frf(frf_crlb_input(sim));
  IdentifyOptions o;
  o.model = model;
  BroadPeakCounts c;
  for (int k = 0; k < tables; ++k) {
    sim.seed = first_seed + static_cast<std::uint64_t>(k);
    auto id = identify_frf(simulate_frf(sim), o);
    if (!id) {
      ++c.refused;
      continue;
    }
    c.second_look += has_warning(*id, "the band around the highest line of |H| (a noise spike?)");
    const Estimate& e = id->recommended;
    c.wrong += !(std::abs(e.natural_frequency_hz - 10.0) <= 10.0 * bound.std_fn_hz &&
                 std::abs(e.damping_ratio - 0.2) <= 10.0 * bound.std_zeta);
  }
  return c;
}

// A noise spike on the top of a broad peak makes the line-level half-power width a line or
// two: the automatic band became too narrow to show the resonance (its F test refused it, or the
// fit lost it, in 2-8 % of the tables), and the start too narrow for the fit's start search (one
// table gave f_n = 0.25 Hz). The band now comes from the wider of the raw and the 5-line-average
// width, and the fit is also started from the latter. No table may give a wrong answer.
TEST(IdentifyFrf, BroadPeakAtLowSnrKeepsABandThatShowsIt) {
  for (FrfModel model : {FrfModel::kAccelerance, FrfModel::kTransmittedForce}) {
    const BroadPeakCounts c = identify_broad_peaks_at_10db(model, 1, 100);
    EXPECT_EQ(c.wrong, 0) << to_string(model);
    EXPECT_LE(c.refused, 2) << to_string(model);
  }
}

// The same broad peaks, 250 tables of each of three models whose |H| does not fall away from the
// peak: in 0.6-0.8 % of them the highest line is a noise spike on the floor or on the top of the
// peak, and the band around it held no resonance (refused by the F test, or |H| highest at its
// edge). The band is then chosen from the 5-line average of |H|, then it is the whole table:
// none may be refused or wrong, and each second look says so.
TEST(IdentifyFrf, NoiseSpikeThatMisplacesTheBandIsLookedPast) {
  for (FrfModel model :
       {FrfModel::kEccentricMass, FrfModel::kTransmittedForce, FrfModel::kAccelerance}) {
    const BroadPeakCounts c = identify_broad_peaks_at_10db(model, 1000, 250);
    EXPECT_EQ(c.wrong, 0) << to_string(model);
    EXPECT_EQ(c.refused, 0) << to_string(model);
    EXPECT_GE(c.second_look, 1) << to_string(model);
  }
}

// Three tables of the accuracy benchmark at 10 dB (bench/accuracy.cpp's seeds) whose highest line
// is a noise spike beside the resonance: the automatic band around it missed the peak, and the
// fit found f_n outside that band (right, but marked invalid). The band is now chosen again, and
// the estimate is valid and near the truth.
TEST(IdentifyFrf, FitOutsideTheAutomaticBandGetsASecondLook) {
  struct Case {
    FrfModel model;
    double zeta;
    std::uint64_t seed;
  };
  for (const Case& c : {Case{FrfModel::kSeismometer, 0.001, 17221941755741666360ULL},
                        Case{FrfModel::kSeismometer, 0.2, 11875697844500967827ULL},
                        Case{FrfModel::kAccelerometer, 0.01, 1468883045767598063ULL}}) {
    FrfSimulation sim;
    sim.natural_frequency_hz = 10.0;
    sim.damping_ratio = c.zeta;
    sim.model = c.model;
    sim.min_frequency_hz = 10.0 * std::max(0.05, 1.0 - 8.0 * c.zeta);
    sim.max_frequency_hz = 10.0 * (1.0 + 8.0 * c.zeta);
    sim.lines = 161;
    double peak = 0.0;
    for (const auto& h : simulate_frf(sim).response) peak = std::max(peak, std::abs(h));
    sim.noise_std = peak * std::pow(10.0, -10.0 / 20.0);
    sim.seed = c.seed;
    const CrlbResult bound = crlb_frf(frf_crlb_input(sim));
    IdentifyOptions o;
    o.model = c.model;
    auto id = identify_frf(simulate_frf(sim), o);
    ASSERT_TRUE(id.has_value()) << id.error().message;
    const Estimate& e = id->recommended;
    EXPECT_TRUE(e.valid) << e.note;
    EXPECT_TRUE(has_warning(*id, "the band around the highest line of |H| (a noise spike?)"));
    EXPECT_FALSE(has_warning(*id, "lies outside the band"));
    EXPECT_NEAR(e.natural_frequency_hz, 10.0, 5.0 * bound.std_fn_hz) << to_string(c.model);
    EXPECT_NEAR(e.damping_ratio, c.zeta, 5.0 * bound.std_zeta) << to_string(c.model);
  }
}

// Complex noise alone, 161 or 1000 lines: the F test counts the fitted resonance's parameters
// but not that f_n was free to settle on the highest of the lines, and a narrow resonance fits
// one line (2 % and 6 % of such tables were "identified"; 0.15 % and 0.3 % now). An unresolved
// fit must now rise above the noise more than the largest of the band's noise lines does but
// once in 100.
TEST(IdentifyFrf, ComplexNoiseAloneIsRefused) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01;
  for (const int lines : {161, 1000}) {
    const int tables = lines == 161 ? 400 : 20;
    int identified = 0, spikes = 0;
    for (int k = 0; k < tables; ++k) {
      FrfRecord rec;
      rec.name = "H";
      for (int j = 0; j < lines; ++j) {
        rec.frequency_hz.push_back(1.0 + 0.1 * j);
        rec.response.emplace_back(n01(rng), n01(rng));
      }
      auto id = identify_frf(rec, {});
      if (id) {
        ++identified;
        continue;
      }
      EXPECT_EQ(id.error().code, ErrorCode::kNotIdentifiable) << id.error().message;
      spikes += id.error().message.find("a noise spike?") != std::string::npos;
    }
    EXPECT_LE(identified, lines == 161 ? 3 : 1) << lines << " lines";
    if (lines == 161) {
      EXPECT_GE(spikes, 1);
    }
  }
}

// An unresolved peak (half-power band 0.4 lines) 200 noise std high is no noise spike.
TEST(IdentifyFrf, UnresolvedPeakFarAboveTheNoiseIsIdentified) {
  const double fn = 31.4, z = 0.002;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    FrfRecord rec = make_record(FrfModel::kReceptance, fn, z, 20.0, 45.0, 2 * z * fn / 0.4);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n01;
    double peak = 0.0;
    for (const Complex& h : rec.response) peak = std::max(peak, std::abs(h));
    for (Complex& h : rec.response) h += 0.005 * peak * Complex(n01(rng), n01(rng));
    auto id = identify_frf(rec, {});
    ASSERT_TRUE(id.has_value()) << seed << ": " << id.error().message;
    // A note on the fit, not a warning (the model describes the record: zeta holds).
    EXPECT_FALSE(has_warning(*id, "half-power band")) << seed;
    EXPECT_NE(find(*id, "frf_fit")->note.find("the fitted half-power band spans only"), std::string::npos) << seed;
    EXPECT_NEAR(id->recommended.natural_frequency_hz, fn, 0.01 * fn) << seed;
  }
}

TEST(IdentifyFrf, UnresolvedHalfPowerBandIsFlaggedButTheFitIsExact) {
  const double fn = 31.4, z = 0.012;
  const FrfRecord rec = make_record(FrfModel::kReceptance, fn, z, 20.0, 45.0, 2 * z * fn / 1.3);
  auto id = identify_frf(rec, {});
  ASSERT_TRUE(id.has_value()) << id.error().message;
  // A note on the half-power estimates (not valid, so not recommended), not a warning.
  EXPECT_FALSE(has_warning(*id, "unresolved"));
  EXPECT_NE(find(*id, "half_power")->note.find("unresolved (1.3 lines in the band)"), std::string::npos);
  EXPECT_FALSE(find(*id, "half_power")->valid);
  EXPECT_EQ(id->recommended.method, "frf_fit");
  EXPECT_NEAR(id->recommended.natural_frequency_hz, fn, 1e-6 * fn);
  EXPECT_NEAR(id->recommended.damping_ratio, z, 1e-6 * z);
}

TEST(IdentifyFrf, PhaseOfTheWrongModelIsReported) {
  const double fn = 20.0, z = 0.03;
  const FrfRecord acc = make_record(FrfModel::kAccelerance, fn, z, 10.0, 30.0, 0.02);
  IdentifyOptions o;
  o.model = FrfModel::kAccelerance;
  auto right = identify_frf(acc, o);
  ASSERT_TRUE(right.has_value());
  EXPECT_FALSE(has_warning(*right, "fitted phase suggests"));
  // Mobility data fitted as receptance or as accelerance: 90 deg off either way.
  const FrfRecord mob = make_record(FrfModel::kMobility, fn, z, 10.0, 30.0, 0.02);
  for (FrfModel m : {FrfModel::kReceptance, FrfModel::kAccelerance}) {
    o.model = m;
    auto mobility = identify_frf(mob, o);
    ASSERT_TRUE(mobility.has_value());
    EXPECT_TRUE(has_warning(*mobility, "fitted phase suggests this is not"));
    EXPECT_TRUE(has_warning(*mobility, "looks like mobility data"));
  }
}

// A negative residue (a transfer FRF with the response beyond a node of the mode, or the
// opposite sign convention for force) puts the phase near 180 deg: not a wrong shape, and it
// leaves f_n and zeta as they are, so no phase warning.
TEST(IdentifyFrf, NegativeResidueIsNotAWrongShape) {
  const double fn = 20.0, z = 0.03;
  for (FrfModel m : {FrfModel::kReceptance, FrfModel::kMobility, FrfModel::kAccelerance}) {
    FrfRecord rec = make_record(m, fn, z, 10.0, 30.0, 0.02);
    for (Complex& h : rec.response) h = -h;
    IdentifyOptions o;
    o.model = m;
    auto id = identify_frf(rec, o);
    ASSERT_TRUE(id.has_value());
    EXPECT_FALSE(has_warning(*id, "fitted phase suggests")) << to_string(m);
    EXPECT_NEAR(id->recommended.natural_frequency_hz, fn, 1e-6 * fn);  // noise-free data
    EXPECT_NEAR(id->recommended.damping_ratio, z, 1e-6 * z);
  }
}

// A receptance table of three well-separated modes (residues 1, 0.4, 0.3) with seeded complex
// noise: the top level is the dominant mode, and `modes` lists all three, each within 4 of its
// standard errors of the truth; a one-mode table of the same noise lists one mode.
TEST(IdentifyFrf, EveryResonanceOfTheTableIsInModes) {
  struct Mode { double fn, zeta, gain; };
  const Mode truth[] = {{20.0, 0.02, 1.0}, {60.0, 0.01, 0.4}, {110.0, 0.015, 0.3}};
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.01 / std::sqrt(2.0));
    FrfRecord three, one;
    three.source = one.source = "synthetic";
    three.name = one.name = "H";
    for (double f = 0.5; f < 150.0; f += 0.25) {
      Complex h3 = 0.0;
      for (const Mode& m : truth) h3 += m.gain * frf_shape(FrfModel::kReceptance, f / m.fn, m.zeta);
      const Complex e(noise(rng), noise(rng));
      three.frequency_hz.push_back(f);
      three.response.push_back(h3 + e);
      one.frequency_hz.push_back(f);
      one.response.push_back(truth[0].gain * frf_shape(FrfModel::kReceptance, f / truth[0].fn, truth[0].zeta) + e);
    }
    IdentifyOptions o;
    o.model = FrfModel::kReceptance;
    auto id = identify_frf(three, o);
    ASSERT_TRUE(id.has_value()) << id.error().message;
    EXPECT_NEAR(id->recommended.natural_frequency_hz, truth[0].fn, 4.0 * id->recommended.natural_frequency_hz_std);
    ASSERT_EQ(id->modes.size(), 3u) << "seed " << seed;
    for (std::size_t k = 0; k < 3; ++k) {
      const ModeEstimate& m = id->modes[k];
      EXPECT_NEAR(m.natural_frequency_hz, truth[k].fn, 4.0 * m.natural_frequency_hz_std) << k;
      EXPECT_NEAR(m.damping_ratio, truth[k].zeta, 4.0 * m.damping_ratio_std) << k;
      ASSERT_EQ(m.amplitude.size(), 1u);
      EXPECT_NEAR(m.amplitude[0], truth[k].gain, 0.05 * truth[k].gain) << k;
    }
    auto single = identify_frf(one, o);
    ASSERT_TRUE(single.has_value());
    EXPECT_EQ(single->modes.size(), 1u) << "seed " << seed;
    // A band given: that band's mode only.
    o.band = Band{50.0, 70.0};
    auto banded = identify_frf(three, o);
    ASSERT_TRUE(banded.has_value());
    ASSERT_EQ(banded->modes.size(), 1u);
    EXPECT_NEAR(banded->modes[0].natural_frequency_hz, truth[1].fn, 4.0 * banded->modes[0].natural_frequency_hz_std);
  }
}

TEST(IdentifyFrf, ConjugateConventionIsDetected) {
  const double fn = 20.0, z = 0.03;
  FrfRecord rec = make_record(FrfModel::kReceptance, fn, z, 10.0, 30.0, 0.05);
  for (Complex& h : rec.response) h = std::conj(h);
  auto id = identify_frf(rec, {});
  ASSERT_TRUE(id.has_value());
  EXPECT_TRUE(has_warning(*id, "opposite sign convention"));
  EXPECT_NEAR(id->recommended.natural_frequency_hz, fn, 1e-6 * fn);
  EXPECT_NEAR(id->recommended.damping_ratio, z, 1e-6 * z);
}

TEST(IdentifyFrf, CoherenceWeightsAndLowCoherenceWarning) {
  const double fn = 20.0, z = 0.03;
  FrfRecord rec = make_record(FrfModel::kReceptance, fn, z, 10.0, 30.0, 0.05);
  rec.coherence.assign(rec.size(), 0.95);
  auto good = identify_frf(rec, {});
  ASSERT_TRUE(good.has_value());
  EXPECT_FALSE(has_warning(*good, "coherence"));
  EXPECT_NEAR(good->recommended.damping_ratio, z, 1e-6 * z);
  EXPECT_THAT(good->recommended.note, HasSubstr("weighted by coherence"));
  for (std::size_t j = 0; j < rec.size(); ++j)
    if (std::abs(rec.frequency_hz[j] - fn) < 2.0) rec.coherence[j] = 0.3;
  auto low = identify_frf(rec, {});
  ASSERT_TRUE(low.has_value());
  EXPECT_TRUE(has_warning(*low, "coherence near the resonance is low (0.3)"));
  EXPECT_NEAR(low->recommended.damping_ratio, z, 1e-6 * z);  // noise-free: weights are moot
}

TEST(IdentifyFrf, MagnitudeOnlyMassAndCurves) {
  const double fn = 15.0, z = 0.04;
  FrfRecord rec = make_record(FrfModel::kReceptance, fn, z, 5.0, 25.0, 0.05);
  for (Complex& h : rec.response) h = Complex(std::abs(h), 0.0);
  rec.has_phase = false;
  IdentifyOptions o;
  o.mass_kg = 2.0;
  o.keep_curves = true;
  auto id = identify_frf(rec, o);
  ASSERT_TRUE(id.has_value()) << id.error().message;
  EXPECT_NEAR(id->recommended.natural_frequency_hz, fn, 1e-6 * fn);
  EXPECT_NEAR(id->recommended.damping_ratio, z, 1e-6 * z);
  EXPECT_THAT(id->recommended.note, HasSubstr("no phase"));
  EXPECT_EQ(id->fit.parameters, 3u);
  ASSERT_TRUE(id->physical.has_value());
  const double k = 2.0 * std::pow(kTwoPi * fn, 2);
  EXPECT_NEAR(id->physical->stiffness_n_per_m, k, 1e-5 * k);
  EXPECT_NEAR(id->physical->damping_n_s_per_m, 2 * z * std::sqrt(k * 2.0),
              1e-5 * 2 * z * std::sqrt(k * 2.0));
  ASSERT_EQ(id->curves.x.size(), id->samples_used);
  ASSERT_EQ(id->curves.data.size(), id->samples_used);
  ASSERT_EQ(id->curves.fit.size(), id->samples_used);
  EXPECT_TRUE(id->curves.data_imag.empty());
  for (std::size_t j = 0; j < id->samples_used; ++j)
    EXPECT_NEAR(id->curves.fit[j], id->curves.data[j], 1e-6 * id->curves.data[j]);
}

// The shared case set: f_n within 1 %, zeta within 10 % (15 % for frf_sparse_stepped).
// The hook of issue 22 item 2: an FRF with multiplicative noise (5 %, the shape not given) is
// refitted with weights 1 / |H_model| and says so; its 95 % intervals cover the truth about as
// often as they should over 40 seeded records (at least 34: 95 % expected, 34 is 2.9 binomial
// std below); the same FRFs with white additive noise keep the unweighted fit (no refit, no
// warning) on at least 39 of 40 (the Breusch-Pagan test's level is 0.1 %).
TEST(IdentifyFrf, MultiplicativeNoiseIsRefittedWhiteIsNot) {
  constexpr int kRecords = 40;
  const std::string said = "noise grows with |H|";
  int covered_fn = 0, covered_z = 0, refitted = 0, white_refitted = 0;
  for (int k = 0; k < kRecords; ++k) {
    FrfSimulation sim;
    sim.natural_frequency_hz = 40.0;
    sim.damping_ratio = 0.02;
    sim.min_frequency_hz = 4.0;
    sim.max_frequency_hz = 80.0;
    sim.lines = 200;
    FrfRecord frf = simulate_frf(sim);
    FrfRecord white = frf;
    std::mt19937_64 rng(900 + k);
    std::normal_distribution<double> n(0.0, 0.05 / std::sqrt(2.0));
    double peak = 0;
    for (const Complex& h : frf.response) peak = std::max(peak, std::abs(h));
    std::normal_distribution<double> a(0.0, 2e-3 * peak);
    for (Complex& h : frf.response) h *= Complex(1.0 + n(rng), n(rng));
    for (Complex& h : white.response) h += Complex(a(rng), a(rng));
    auto id = identify_frf(frf, {});
    ASSERT_TRUE(id.has_value()) << id.error().message;
    refitted += has_warning(*id, said) ? 1 : 0;
    const Estimate& e = id->recommended;
    covered_fn += std::abs(e.natural_frequency_hz - 40.0) <= 1.96 * e.natural_frequency_hz_std;
    covered_z += std::abs(e.damping_ratio - 0.02) <= 1.96 * e.damping_ratio_std;
    auto w = identify_frf(white, {});
    ASSERT_TRUE(w.has_value()) << w.error().message;
    white_refitted += has_warning(*w, said) ? 1 : 0;
  }
  EXPECT_GE(refitted, kRecords - 1);
  EXPECT_GE(covered_fn, 34);
  EXPECT_GE(covered_z, 34);
  EXPECT_LE(white_refitted, 1);
}

TEST(IdentifyFrf, SharedCases) {
  std::ifstream in(kShared / "cases" / "manifest.json");
  ASSERT_TRUE(in) << "no manifest";
  const auto manifest = nlohmann::json::parse(in);
  int identified = 0;
  for (const auto& c : manifest) {
    const std::string name = c["name"];
    const fs::path file = kShared / "cases" / c["file"].get<std::string>();
    if (name == "bad_frf_no_peak") {
      auto rec = load_frf(file);
      ASSERT_TRUE(rec.has_value());
      auto id = identify_frf(*rec, {});
      ASSERT_FALSE(id.has_value());
      EXPECT_EQ(id.error().code, ErrorCode::kNotIdentifiable);
      continue;
    }
    if (name.rfind("frf_", 0) != 0) continue;
    auto rec = load_frf(file);
    ASSERT_TRUE(rec.has_value()) << rec.error().to_string();
    IdentifyOptions o;
    o.model = *parse_frf_model(c["model"].get<std::string>());
    auto id = identify_frf(*rec, o);
    ASSERT_TRUE(id.has_value()) << name << ": " << id.error().to_string();
    const double fn = c["fn"], zeta = c["zeta"];
    const double zeta_tol = name == "frf_sparse_stepped" ? 0.15 : 0.10;
    EXPECT_NEAR(id->recommended.natural_frequency_hz / fn - 1, 0.0, 0.01) << name;
    EXPECT_NEAR(id->recommended.damping_ratio / zeta - 1, 0.0, zeta_tol) << name;
    EXPECT_EQ(id->recommended.method, "frf_fit") << name;
    // The reported standard errors are consistent with the actual errors (5 sigma).
    EXPECT_LT(std::abs(id->recommended.natural_frequency_hz - fn),
              5 * id->recommended.natural_frequency_hz_std)
        << name;
    EXPECT_LT(std::abs(id->recommended.damping_ratio - zeta), 5 * id->recommended.damping_ratio_std)
        << name;
    ++identified;
  }
  EXPECT_GE(identified, 7);
}

Identification identify_real(const std::string& file, const std::string& column, FrfModel model,
                             double lo, double hi) {
  auto rec = load_frf(kShared / "real_records" / "frf" / file, column);
  EXPECT_TRUE(rec.has_value()) << (rec ? "" : rec.error().to_string());
  if (!rec) return {};
  IdentifyOptions o;
  o.model = model;
  o.band = Band{lo, hi};
  auto id = identify_frf(*rec, o);
  EXPECT_TRUE(id.has_value()) << file << " " << column << ": "
                              << (id ? "" : id.error().to_string());
  return id ? *id : Identification{};
}

// README.md B1: the published f_n is 212.0925 Hz; the decay gives zeta ~ 0.0009.
TEST(IdentifyFrfReal, VtbCase1) {
  const Identification id =
      identify_real("vtb_case1_frf.csv", "", FrfModel::kReceptance, 150.0, 300.0);
  EXPECT_NEAR(id.recommended.natural_frequency_hz, 212.09, 0.1);
  EXPECT_GE(id.recommended.damping_ratio, 0.0006);
  EXPECT_LE(id.recommended.damping_ratio, 0.0012);
  // 1.1 lines at half power: a note on the half-power estimate (not valid), not a warning.
  EXPECT_NE(find(id, "half_power")->note.find("unresolved"), std::string::npos);
  EXPECT_TRUE(has_warning(id, "coherence"));   // about 0.3 near the peak
}

// README.md B2: published f_n 192.59 Hz; a noisy FRF.
TEST(IdentifyFrfReal, VtbCase2) {
  const Identification id =
      identify_real("vtb_case2_frf.csv", "", FrfModel::kReceptance, 150.0, 300.0);
  EXPECT_GE(id.recommended.natural_frequency_hz, 192.0);
  EXPECT_LE(id.recommended.natural_frequency_hz, 192.8);
}

// README.md B3: H5, mode 1 at 6.44-6.46 Hz, zeta ~ 0.008.
TEST(IdentifyFrfReal, Vtb73CantileverH5) {
  for (FrfModel m : {FrfModel::kReceptance, FrfModel::kAccelerance}) {
    const Identification id = identify_real("vtb7_3_cantilever_frf_6pts.csv", "H5", m, 3.0, 12.0);
    EXPECT_GE(id.recommended.natural_frequency_hz, 6.42) << to_string(m);
    EXPECT_LE(id.recommended.natural_frequency_hz, 6.47) << to_string(m);
    EXPECT_GE(id.recommended.damping_ratio, 0.005) << to_string(m);
    EXPECT_LE(id.recommended.damping_ratio, 0.011) << to_string(m);
  }
}

// README.md B4: accelerance, 1 Hz lines, the 52 Hz peak 1-2 lines wide.
TEST(IdentifyFrfReal, PyuffBeamAccelerance) {
  for (const char* column : {"H1", "H2", "H3"}) {
    const Identification id = identify_real("pyuff_beam_accelerance_3pts.csv", column,
                                            FrfModel::kAccelerance, 40.0, 70.0);
    EXPECT_NEAR(id.recommended.natural_frequency_hz, 51.5, 0.3) << column;
    EXPECT_FALSE(find(id, "half_power")->valid) << column;
    EXPECT_NE(find(id, "half_power")->note.find("unresolved"), std::string::npos) << column;
    EXPECT_NE(find(id, "frf_fit")->note.find("half-power band spans only"), std::string::npos) << column;
    EXPECT_FALSE(has_warning(id, "fitted phase suggests")) << column;
  }
}

}  // namespace
}  // namespace sdofid
