// identify_free_decay: accuracy against the truth and the Cramer-Rao bound over a grid of
// f_n, zeta, sample rate, SNR and sensor quantity; refusals of records without a decay.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "sdofid/model/crlb.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/model/simulate.hpp"

namespace sdofid {
namespace {

struct GridPoint {
  double fn, zeta, samples_per_cycle, snr_db;
  Quantity quantity;
};

std::string describe(const GridPoint& g) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "f_n %g Hz, zeta %g, %g samples/cycle, %g dB, quantity %d", g.fn,
                g.zeta, g.samples_per_cycle, g.snr_db, static_cast<int>(g.quantity));
  return buf;
}

DecaySimulation simulation_for(const GridPoint& g, std::uint64_t seed) {
  DecaySimulation s;
  s.natural_frequency_hz = g.fn;
  s.damping_ratio = g.zeta;
  s.sample_rate_hz = g.samples_per_cycle * g.fn;
  s.quantity = g.quantity;
  s.amplitude = 1.0;
  s.phase_rad = 0.3;
  s.offset = 0.1;
  s.noise_std = std::pow(10.0, -g.snr_db / 20.0);
  s.seed = seed;
  // Long enough to ring down into the noise, at most 60 cycles (and 30000 samples).
  const double wn = kTwoPi * g.fn;
  const double slow_rate = g.zeta < 1 ? g.zeta * wn : wn * (g.zeta - std::sqrt(g.zeta * g.zeta - 1));
  const double t_noise = std::log(10.0 / s.noise_std) / slow_rate;
  const double duration = std::min(t_noise, 60.0 / g.fn);
  s.samples = static_cast<std::size_t>(std::clamp(duration * s.sample_rate_hz, 200.0, 30000.0));
  return s;
}

// The grid: every (f_n, zeta) pair, each with three (sample rate, SNR, quantity) variants
// rotated through so that every value of each axis meets every other value of the others.
std::vector<GridPoint> grid() {
  const double fns[] = {0.05, 3.0, 200.0, 20000.0};
  const double zetas[] = {1e-4, 0.01, 0.1, 0.5, 1.0, 3.0};
  const double spcs[] = {8.0, 30.0, 200.0};
  const double snrs[] = {10.0, 30.0, 60.0};
  const Quantity qs[] = {Quantity::kDisplacement, Quantity::kVelocity, Quantity::kAcceleration};
  std::vector<GridPoint> g;
  int k = 0;
  for (double fn : fns) {
    for (double z : zetas) {
      for (int v = 0; v < 3; ++v, ++k) {
        g.push_back({fn, z, spcs[(k + v) % 3], snrs[(k / 3 + v) % 3], qs[(k / 9 + v) % 3]});
      }
    }
  }
  return g;
}

// Over the grid, each estimate is within a stated multiple of the Cramer-Rao bound of the same
// record (decay part, every nuisance parameter unknown): 5 CRLB at 30 dB and above, 8 at 10 dB
// where the threshold region begins. For an efficient unbiased estimator a 5-sigma miss has a
// probability of 6e-7 per point: a failure here means a real loss of accuracy.
TEST(IdentifyDecayProperty, ErrorsWithinAMultipleOfTheCramerRaoBound) {
  int checked = 0;
  for (const GridPoint& g : grid()) {
    const DecaySimulation sim = simulation_for(g, 1000 + checked);
    const TimeRecord rec = simulate_free_decay(sim);
    ASSERT_GT(rec.size(), 0u) << describe(g);
    const CrlbResult bound = crlb_free_decay(decay_crlb_input(sim));
    ASSERT_TRUE(bound.valid) << describe(g);
    // A zeta that the record cannot resolve (bound > 30 % of zeta) is not asked for.
    const bool zeta_resolvable = bound.rel_zeta < 0.3;
    const bool fn_resolvable = bound.rel_fn < 0.3;
    auto id = identify_free_decay(rec, rec.channels.size() - 1);
    if (!zeta_resolvable && !fn_resolvable) continue;
    ASSERT_TRUE(id) << describe(g) << ": " << id.error().message;
    const double k = g.snr_db >= 30 ? 5.0 : 8.0;
    const double ef = std::abs(id->recommended.natural_frequency_hz / g.fn - 1.0);
    const double ez = std::abs(id->recommended.damping_ratio / g.zeta - 1.0);
    if (fn_resolvable) {
      EXPECT_LE(ef, k * bound.rel_fn + 1e-9) << describe(g) << " err/CRLB " << ef / bound.rel_fn;
    }
    if (zeta_resolvable) {
      EXPECT_LE(ez, k * bound.rel_zeta + 1e-9) << describe(g) << " err/CRLB " << ez / bound.rel_zeta;
    }
    ++checked;
  }
  EXPECT_GE(checked, 55);  // most of the 72 points are resolvable
}

TEST(IdentifyDecay, NoiseFreeRecordsAreRecoveredTo1e6) {
  for (const GridPoint& g : {GridPoint{0.05, 0.02, 40, 0, Quantity::kDisplacement},
                             GridPoint{20000, 0.001, 12, 0, Quantity::kAcceleration},
                             GridPoint{7, 0.3, 50, 0, Quantity::kVelocity},
                             GridPoint{7, 1.0, 50, 0, Quantity::kDisplacement},
                             GridPoint{7, 2.5, 50, 0, Quantity::kDisplacement}}) {
    DecaySimulation sim = simulation_for(g, 1);
    sim.noise_std = 0.0;
    sim.samples = g.zeta >= 1 ? 600 : 3000;
    const TimeRecord rec = simulate_free_decay(sim);
    auto id = identify_free_decay(rec, 0);
    ASSERT_TRUE(id) << describe(g) << ": " << id.error().message;
    EXPECT_NEAR(id->recommended.natural_frequency_hz / g.fn, 1.0, 1e-6) << describe(g);
    EXPECT_NEAR(id->recommended.damping_ratio / g.zeta, 1.0, 1e-6) << describe(g);
  }
}

TEST(IdentifyDecay, PreprocessingPretriggerDriftAndSecondMode) {
  DecaySimulation sim;
  sim.natural_frequency_hz = 7.3;
  sim.damping_ratio = 0.012;
  sim.sample_rate_hz = 256;
  sim.samples = 5000;
  sim.pretrigger_samples = 700;
  sim.offset = 0.4;
  sim.drift_per_s = 0.01;
  sim.second_mode = SecondMode{31.0, 0.01, 0.2, 0.0};
  sim.noise_std = 0.01;
  const TimeRecord rec = simulate_free_decay(sim);
  auto id = identify_free_decay(rec, 0);
  ASSERT_TRUE(id) << id.error().message;
  const CrlbResult b = crlb_free_decay(decay_crlb_input(sim));
  EXPECT_NEAR(id->recommended.natural_frequency_hz / 7.3, 1.0, 5 * b.rel_fn);
  EXPECT_NEAR(id->recommended.damping_ratio / 0.012, 1.0, 5 * b.rel_zeta);
  // The window starts at the release (700 / 256 s), not in the pre-trigger part.
  EXPECT_NEAR(id->window_start_s, 700.0 / 256.0, 0.1);
  EXPECT_LT(id->window_end_s, rec.time_s.back() + 1e-9);
  bool mentions_pretrigger = false, mentions_mode = false;
  for (const auto& w : id->warnings) {
    mentions_pretrigger |= w.find("pre-trigger") != std::string::npos;
    mentions_mode |= w.find("mode") != std::string::npos;
  }
  EXPECT_TRUE(mentions_pretrigger);
  EXPECT_TRUE(mentions_mode);
}

TEST(IdentifyDecay, PreTriggerShorterThanAPeriodIsSkipped) {
  // A velocity decay released from rest after 9 to 30 quiet samples (a quarter of the period of
  // 35 samples and more): fitting from the record start (the pre-trigger's zeros beside the
  // rising decay) missed zeta by 20 to 40 %; the window must start at the release.
  for (const std::size_t pre : {9u, 11u, 20u, 30u}) {
    for (const double zeta : {0.03, 0.108}) {
      DecaySimulation sim;
      sim.natural_frequency_hz = 142.64;
      sim.damping_ratio = zeta;
      sim.sample_rate_hz = 5000;
      sim.samples = 1024 - pre;
      sim.pretrigger_samples = pre;
      sim.quantity = Quantity::kVelocity;
      sim.amplitude = 135.0;
      sim.noise_std = 1.35;  // 40 dB
      sim.seed = 7 + pre;
      const TimeRecord rec = simulate_free_decay(sim);
      auto id = identify_free_decay(rec, 0);
      ASSERT_TRUE(id) << pre << ": " << id.error().message;
      const CrlbResult b = crlb_free_decay(decay_crlb_input(sim));
      EXPECT_NEAR(id->recommended.natural_frequency_hz / 142.64, 1.0, 5 * b.rel_fn) << pre;
      EXPECT_NEAR(id->recommended.damping_ratio / zeta, 1.0, 5 * b.rel_zeta) << pre << " " << zeta;
      // At the release or a sample or two after it (the release sample is ~0, the next rise).
      EXPECT_GE(id->window_start_s, (static_cast<double>(pre) - 0.5) / 5000.0) << pre;
      EXPECT_LE(id->window_start_s, (static_cast<double>(pre) + 2.5) / 5000.0) << pre;
    }
  }
}

TEST(IdentifyDecay, ARecordRingingFromItsFirstSampleKeepsItsStart) {
  // Released at sample 0 from its equilibrium (a velocity decay starting at its zero crossing's
  // opposite: phase such that the first samples rise through the 4-std band): no pre-trigger.
  for (const double phase : {0.0, 1.2, 1.5707963, 2.0}) {
    DecaySimulation sim;
    sim.natural_frequency_hz = 142.64;
    sim.damping_ratio = 0.03;
    sim.sample_rate_hz = 5000;
    sim.samples = 1024;
    sim.phase_rad = phase;
    sim.amplitude = 100.0;
    sim.noise_std = 1.0;
    sim.seed = 3;
    const TimeRecord rec = simulate_free_decay(sim);
    auto id = identify_free_decay(rec, 0);
    ASSERT_TRUE(id) << id.error().message;
    EXPECT_LT(id->window_start_s, 0.25 / 142.64) << phase;
    EXPECT_NEAR(id->recommended.natural_frequency_hz / 142.64, 1.0, 0.005) << phase;
  }
}

TEST(IdentifyDecay, BandChoosesTheMode) {
  DecaySimulation sim;
  sim.natural_frequency_hz = 12.0;
  sim.damping_ratio = 0.01;
  sim.sample_rate_hz = 500;
  sim.samples = 5000;
  sim.second_mode = SecondMode{70.0, 0.004, 0.5, 0.0};
  sim.noise_std = 0.005;
  const TimeRecord rec = simulate_free_decay(sim);
  IdentifyOptions o;
  o.band = Band{50.0, 90.0};
  auto id = identify_free_decay(rec, 0, o);
  ASSERT_TRUE(id) << id.error().message;
  EXPECT_NEAR(id->recommended.natural_frequency_hz, 70.0, 0.01);
  EXPECT_NEAR(id->recommended.damping_ratio, 0.004, 0.0004);
  ASSERT_TRUE(id->band.has_value());
}

TEST(IdentifyDecay, ReportedStandardErrorsCoverTheTruth) {
  // 95 % intervals (estimate +- 1.96 std) over 100 seeds: between 88 and 100 inside.
  int inside_f = 0, inside_z = 0;
  const int runs = 100;
  for (int k = 0; k < runs; ++k) {
    DecaySimulation sim;
    sim.natural_frequency_hz = 25.0;
    sim.damping_ratio = 0.02;
    sim.sample_rate_hz = 400;
    sim.samples = 2000;
    sim.quantity = Quantity::kAcceleration;
    sim.noise_std = 0.03;
    sim.seed = 77 + k;
    auto id = identify_free_decay(simulate_free_decay(sim), 0);
    ASSERT_TRUE(id);
    inside_f += std::abs(id->recommended.natural_frequency_hz - 25.0) < 1.96 * id->recommended.natural_frequency_hz_std;
    inside_z += std::abs(id->recommended.damping_ratio - 0.02) < 1.96 * id->recommended.damping_ratio_std;
  }
  EXPECT_GE(inside_f, 88);
  EXPECT_GE(inside_z, 88);
}

double number_of(const Estimate& e, const std::string& name) {
  for (const auto& [k, v] : e.numbers)
    if (k == name) return v;
  return std::nan("");
}

// Over-damped (zeta = 1.5) at 20 samples per natural period and 20 dB: the fast exponential
// (time constant 1.2 samples) hardly shows, the bound on zeta is 90 % of it, and the fit often
// slides out along the ridge on which only the slow decay rate is fixed (zeta 6 +- 0.8 by the
// curvature, the truth 1.5), or takes the slow exponential for the offset (f_n 0.05 Hz, zeta
// 40). The profile-likelihood interval and the offset check must widen the std to cover it:
// of 60, 37 (zeta) and 31 (f_n) are covered by the curvature's std alone; at least 53 and 50.
TEST(IdentifyDecay, UnresolvedOverDampingGetsAnHonestStd) {
  int inside_z = 0, inside_f = 0, open = 0, identified = 0;
  const int runs = 60;
  for (int k = 0; k < runs; ++k) {
    DecaySimulation sim;
    sim.natural_frequency_hz = 10.0;
    sim.damping_ratio = 1.5;
    sim.sample_rate_hz = 200;
    sim.samples = 67;  // 8 time constants of the slow exponential
    sim.noise_std = 0.1;
    sim.seed = 1000 + k;
    auto id = identify_free_decay(simulate_free_decay(sim), 0);
    if (!id) continue;
    ++identified;
    const Estimate& e = id->recommended;
    inside_z += std::abs(e.damping_ratio - 1.5) <= 1.96 * e.damping_ratio_std;
    inside_f += std::abs(e.natural_frequency_hz - 10.0) <= 1.96 * e.natural_frequency_hz_std;
    if (std::isinf(e.damping_ratio_std)) {
      ++open;
      EXPECT_TRUE(std::isinf(e.natural_frequency_hz_std));
      ASSERT_FALSE(id->warnings.empty());
      const std::string& w = id->warnings.front();
      const bool ridge = w.find("bounds zeta only from below") != std::string::npos;
      const bool offset = w.find("cannot be told from the offset") != std::string::npos;
      EXPECT_TRUE(ridge || offset) << w;
      if (ridge) {
        EXPECT_TRUE(std::isinf(number_of(e, "zeta_95_high")));
        EXPECT_LT(number_of(e, "zeta_95_low"), e.damping_ratio);
      }
    }
  }
  EXPECT_EQ(identified, runs);
  EXPECT_GE(inside_z, 53);
  EXPECT_GE(inside_f, 50);
  EXPECT_GE(open, 20);  // most realisations: the record does not bound zeta from above
}

// Where the record does determine zeta (the same oscillator at 45 dB, 1500 samples at 50 per
// period), the profile interval agrees with the curvature's +-1.96 std and nothing is widened.
TEST(IdentifyDecay, ProfileIntervalAgreesWithTheCurvatureWhenZetaIsDetermined) {
  DecaySimulation sim;
  sim.natural_frequency_hz = 10.0;
  sim.damping_ratio = 1.5;
  sim.sample_rate_hz = 500;
  sim.samples = 1500;
  sim.noise_std = 0.005;
  sim.seed = 5;
  auto id = identify_free_decay(simulate_free_decay(sim), 0);
  ASSERT_TRUE(id);
  const Estimate& e = id->recommended;
  EXPECT_TRUE(id->warnings.empty()) << id->warnings.front();
  const double half = 1.96 * e.damping_ratio_std;
  ASSERT_TRUE(std::isfinite(half) && half > 0);
  EXPECT_NEAR(e.damping_ratio - number_of(e, "zeta_95_low"), half, 0.3 * half);
  EXPECT_NEAR(number_of(e, "zeta_95_high") - e.damping_ratio, half, 0.3 * half);
  EXPECT_NEAR(e.damping_ratio, 1.5, 4 * e.damping_ratio_std);
  // The decay rate the record fixes best: the slow exponential's w_n (zeta - sqrt(zeta^2 - 1)).
  EXPECT_NEAR(number_of(e, "decay_rate_per_s"), kTwoPi * 10.0 * (1.5 - std::sqrt(1.25)),
              0.02 * 24.0);
}

// zeta = 0.001 at 10 dB SNR, 200 cycles: the envelope falls from 1 to 0.28 over the 20 s record
// and hardly any excursion reaches 4 noise std, let alone 6. The whole ring-down must be fitted:
// the decay's extent and a quiet pre-trigger are judged by the mean square as well as by single
// excursions. By excursions alone the window ended after 2-3 s, or began seconds late, in a
// third of these records, with errors up to 30 times the bound.
TEST(IdentifyDecay, LightDampingAt10dBIsFittedOverTheWholeRingDown) {
  for (Quantity q : {Quantity::kDisplacement, Quantity::kVelocity, Quantity::kAcceleration}) {
    int whole = 0;
    double worst = 0.0;
    for (int k = 0; k < 20; ++k) {
      DecaySimulation s;
      s.natural_frequency_hz = 10.0;
      s.damping_ratio = 0.001;
      s.sample_rate_hz = 200.0;
      s.samples = 4000;
      s.quantity = q;
      s.noise_std = std::pow(10.0, -10.0 / 20.0);
      s.seed = 1000 + k;
      const CrlbResult bound = crlb_free_decay(decay_crlb_input(s));
      ASSERT_TRUE(bound.valid);
      auto id = identify_free_decay(simulate_free_decay(s), 0);
      ASSERT_TRUE(id) << id.error().message;
      whole += id->window_start_s < 1.0 && id->window_end_s > 19.9;
      worst = std::max({worst, std::abs(id->recommended.damping_ratio - 0.001) / bound.std_zeta,
                        std::abs(id->recommended.natural_frequency_hz - 10.0) / bound.std_fn_hz});
    }
    EXPECT_EQ(whole, 20) << "quantity " << static_cast<int>(q);
    EXPECT_LT(worst, 5.0) << "quantity " << static_cast<int>(q);
  }
}

// At 10 dB a heavily damped decay shows no peak and no excursion well above the noise after its
// first cycle, yet its tail still informs: the window must not end there. 100 records of zeta =
// 0.2 at 100 samples a period, 5 time constants long (398 samples): each fitted over the whole
// record, none in error by 10 bounds, and R = RMSE / CRLB near the 1.07 / 1.04 of the
// maximum-likelihood fit of the whole record started at the truth (bench/RESULTS.md). With the
// window ending where the excursions stop (about 64 samples), R on these records was 8.2 / 8.1,
// with gross errors.
TEST(IdentifyDecay, HeavyDampingAt10dBKeepsTheTailThatInforms) {
  DecaySimulation s;
  s.natural_frequency_hz = 10.0;
  s.damping_ratio = 0.2;
  s.sample_rate_hz = 1000.0;
  s.samples = 398;
  s.noise_std = std::pow(10.0, -10.0 / 20.0);
  const CrlbResult bound = crlb_free_decay(decay_crlb_input(s));
  ASSERT_TRUE(bound.valid);
  int identified = 0, whole = 0, gross = 0;
  double se_f = 0.0, se_z = 0.0;
  for (int k = 0; k < 100; ++k) {
    s.seed = 5000 + k;
    const TimeRecord rec = simulate_free_decay(s);
    auto id = identify_free_decay(rec, 0);
    if (!id) continue;
    ++identified;
    whole += id->samples_used == rec.size();
    const double ef = (id->recommended.natural_frequency_hz - 10.0) / bound.std_fn_hz;
    const double ez = (id->recommended.damping_ratio - 0.2) / bound.std_zeta;
    gross += std::abs(ef) > 10.0 || std::abs(ez) > 10.0;
    se_f += ef * ef;
    se_z += ez * ez;
  }
  EXPECT_GE(identified, 95);
  EXPECT_EQ(whole, identified);
  EXPECT_EQ(gross, 0);
  EXPECT_LT(std::sqrt(se_f / identified), 1.3);
  EXPECT_LT(std::sqrt(se_z / identified), 1.3);
}

// A second hit long after the first decay has died away is no part of it: the window, which
// on a record this short would otherwise run on to its end, stops a period before the hit.
TEST(IdentifyDecay, ASecondHitLaterEndsTheWindow) {
  DecaySimulation s;
  s.natural_frequency_hz = 10.0;
  s.damping_ratio = 0.3;
  s.sample_rate_hz = 1000.0;
  s.samples = 3000;
  s.noise_std = 0.01;
  const CrlbResult bound = crlb_free_decay(decay_crlb_input(s));
  ASSERT_TRUE(bound.valid);
  for (int k = 0; k < 5; ++k) {
    s.seed = 6000 + k;
    TimeRecord rec = simulate_free_decay(s);
    DecaySimulation hit = s;
    hit.noise_std = 0.0;
    hit.amplitude = 0.8;
    hit.samples = 1000;
    const TimeRecord second = simulate_free_decay(hit);  // from t = 2 s on
    for (std::size_t i = 0; i < 1000; ++i)
      rec.channels[0].values[2000 + i] += second.channels[0].values[i];
    auto id = identify_free_decay(rec, 0);
    ASSERT_TRUE(id) << id.error().message;
    EXPECT_GT(id->window_end_s, 1.0) << "seed " << s.seed;
    EXPECT_LT(id->window_end_s, 2.0) << "seed " << s.seed;
    EXPECT_LT(std::abs(id->recommended.natural_frequency_hz - 10.0), 5.0 * bound.std_fn_hz);
    EXPECT_LT(std::abs(id->recommended.damping_ratio - 0.3), 5.0 * bound.std_zeta);
  }
}

TEST(IdentifyDecay, MassGivesStiffnessAndDamping) {
  DecaySimulation sim;
  sim.natural_frequency_hz = 5.0;
  sim.damping_ratio = 0.05;
  sim.sample_rate_hz = 200;
  sim.samples = 1000;
  IdentifyOptions o;
  o.mass_kg = 2.0;
  auto id = identify_free_decay(simulate_free_decay(sim), 0, o);
  ASSERT_TRUE(id && id->physical);
  const double wn = kTwoPi * 5.0;
  EXPECT_NEAR(id->physical->stiffness_n_per_m, 2.0 * wn * wn, 1e-5 * 2.0 * wn * wn);
  EXPECT_NEAR(id->physical->damping_n_s_per_m, 2 * 0.05 * 2.0 * wn, 1e-5 * 2 * 0.05 * 2.0 * wn);
}

TimeRecord make_record(const std::vector<double>& x, double fs) {
  TimeRecord r;
  r.sample_rate_hz = fs;
  r.channels.push_back({"x", 2, x, ""});
  for (std::size_t i = 0; i < x.size(); ++i) r.time_s.push_back(static_cast<double>(i) / fs);
  return r;
}

TEST(IdentifyDecay, RefusesRecordsWithoutADecay) {
  // Pure noise.
  DecaySimulation sim;
  sim.amplitude = 0.0;
  sim.noise_std = 1.0;
  sim.samples = 5000;
  sim.seed = 3;
  TimeRecord noise = simulate_free_decay(sim);
  if (noise.size() > 0) {
    auto id = identify_free_decay(noise, 0);
    ASSERT_FALSE(id) << "identified f_n " << id->recommended.natural_frequency_hz << " in noise";
    EXPECT_EQ(id.error().code, ErrorCode::kNotIdentifiable);
  }
  // Constant.
  auto flat = identify_free_decay(make_record(std::vector<double>(100, 2.0), 100), 0);
  ASSERT_FALSE(flat);
  EXPECT_EQ(flat.error().code, ErrorCode::kNotIdentifiable);
  EXPECT_NE(flat.error().message.find("constant (2)"), std::string::npos) << flat.error().message;
  // Constant but for the last sample: not called constant (refused for another reason).
  std::vector<double> step(100, 2.0);
  step.back() = 2.5;
  auto last = identify_free_decay(make_record(step, 100), 0);
  ASSERT_FALSE(last);
  EXPECT_EQ(last.error().message.find("constant"), std::string::npos) << last.error().message;
  // Too few samples.
  auto few = identify_free_decay(make_record({1, 0.5, -0.2, 0.1}, 100), 0);
  ASSERT_FALSE(few);
  EXPECT_EQ(few.error().code, ErrorCode::kNotIdentifiable);
  // A third of a cycle of a lightly damped oscillation: too few cycles.
  std::vector<double> part;
  for (int i = 0; i < 200; ++i) part.push_back(std::cos(kTwoPi * 0.3 * i / 200.0 + 0.2));
  auto short_one = identify_free_decay(make_record(part, 200), 0);
  ASSERT_FALSE(short_one);
  EXPECT_EQ(short_one.error().code, ErrorCode::kNotIdentifiable);
}

TEST(IdentifyDecay, SteadySineIsFlaggedAsHardlyDecaying) {
  std::vector<double> x;
  for (int i = 0; i < 4000; ++i) x.push_back(std::sin(kTwoPi * 10 * i / 1000.0) + 1e-3 * std::cos(i * 1.7));
  auto id = identify_free_decay(make_record(x, 1000), 0);
  ASSERT_TRUE(id) << id.error().message;
  EXPECT_NEAR(id->recommended.natural_frequency_hz, 10.0, 1e-4);
  bool warned = false;
  for (const auto& w : id->warnings) warned |= w.find("hardly decays") != std::string::npos;
  EXPECT_TRUE(warned);
}

}  // namespace
}  // namespace sdofid

namespace sdofid {
namespace {

bool any_warning_has(const Identification& id, const std::string& text) {
  for (const auto& w : id.warnings) {
    if (w.find(text) != std::string::npos) return true;
  }
  return false;
}

// Seeded white noise of std `sigma` added to x.
void add_noise(std::vector<double>& x, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  for (double& v : x) v += n(rng);
}

// Three modes, the weaker two near 3 and 7 x f_d (each spectral peak about 15 % of the
// dominant one, well above any distortion harmonic of a decay): all three are modes, none a
// harmonic. The harmonic test's 6 % x n tolerance alone would call both harmonics.
TEST(IdentifyDecay, ModesNearIntegerMultiplesOfTheFundamentalAreModes) {
  const double fs = 2000.0;
  struct M { double fn, zeta, amp, phase; };
  const M modes[] = {{25.0, 0.02, 1.0, 0.3}, {75.8, 0.03, 0.7, 1.1}, {173.5, 0.012, 0.6, -0.4}};
  std::vector<double> x(12000, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = static_cast<double>(i) / fs;
    for (const M& m : modes) {
      const double wn = kTwoPi * m.fn, wd = wn * std::sqrt(1.0 - m.zeta * m.zeta);
      x[i] += m.amp * std::exp(-m.zeta * wn * t) * std::cos(wd * t + m.phase);
    }
  }
  add_noise(x, 1e-3, 21);
  auto id = identify_free_decay(make_record(x, fs), 0);
  ASSERT_TRUE(id) << id.error().message;
  EXPECT_FALSE(any_warning_has(*id, "harmonic"));
  ASSERT_EQ(id->modes.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(id->modes[k].natural_frequency_hz / modes[k].fn, 1.0, 2e-3) << "mode " << k;
    EXPECT_NEAR(id->modes[k].damping_ratio / modes[k].zeta, 1.0, 0.05) << "mode " << k;
  }
}

// A linear decay seen through a sensor with a quadratic term, y = x + c x^2 (c = 0.2 / A, a
// strongly distorting transducer): its second harmonic, c A / 2 of the fundamental at the
// start and decaying twice as fast (a spectral peak of about c A / 4 = 5 % of the dominant
// one), is a harmonic, reported as a nonlinearity; no mode at 2 f_d is added.
TEST(IdentifyDecay, AStrongDistortionHarmonicIsStillAHarmonic) {
  const double fs = 1000.0, fn = 10.0, zeta = 0.01, c = 0.2, wn = kTwoPi * fn;
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  std::vector<double> x(8000);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = static_cast<double>(i) / fs;
    const double u = std::exp(-zeta * wn * t) * std::cos(wd * t + 0.4);
    x[i] = u + c * u * u;
  }
  add_noise(x, 1e-3, 22);
  auto id = identify_free_decay(make_record(x, fs), 0);
  ASSERT_TRUE(id) << id.error().message;
  EXPECT_TRUE(any_warning_has(*id, "harmonic at 2 x f_d"));
  ASSERT_EQ(id->modes.size(), 1u);
  EXPECT_NEAR(id->modes[0].natural_frequency_hz / fn, 1.0, 0.02);
}

}  // namespace
}  // namespace sdofid

namespace sdofid {
namespace {

// A single-mode decay in AR(1) sensor noise of phi 0.9 (its spectrum rises 13 x above the
// median towards 0 Hz): no nuisance mode is fitted to the noise's slow part (before the
// residual peaks had to stand above the floor beside them, 56 % of such records got one:
// bench/false_alarms.cpp), and f_n, zeta are right.
TEST(IdentifyDecay, ColouredNoiseGetsNoNuisanceMode) {
  int with_extra = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    DecaySimulation sim;
    sim.natural_frequency_hz = 40.0;
    sim.damping_ratio = 0.02;
    sim.sample_rate_hz = 1000.0;
    sim.samples = 1000;
    sim.phase_rad = 0.7;
    TimeRecord rec = simulate_free_decay(sim);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0.0, 1.0);
    const double phi = 0.9, sigma = 0.01;
    double e = sigma * g(rng);
    for (double& v : rec.channels[0].values) {
      v += e;
      e = phi * e + sigma * std::sqrt(1.0 - phi * phi) * g(rng);
    }
    auto id = identify_free_decay(rec, 0);
    ASSERT_TRUE(id) << id.error().message;
    with_extra += id->modes.size() > 1 ? 1 : 0;
    EXPECT_NEAR(id->recommended.natural_frequency_hz / 40.0, 1.0, 1e-3) << seed;
    EXPECT_NEAR(id->recommended.damping_ratio / 0.02, 1.0, 0.05) << seed;
  }
  EXPECT_EQ(with_extra, 0);
}

}  // namespace
}  // namespace sdofid
