#include "sdofid/pipeline/ambient.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <cstdio>
#include <map>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "sdofid/model/simulate.hpp"
#include "sdofid/output/report.hpp"

namespace sdofid {
namespace {

const Estimate* find(const Identification& id, const std::string& method) {
  for (const auto& e : id.estimates) {
    if (e.method == method) return &e;
  }
  return nullptr;
}

TimeRecord ambient(double fn, double zeta, double fs, double correlation_times, std::uint64_t seed,
                   Quantity q = Quantity::kDisplacement) {
  AmbientSimulation s;
  s.modes = {{fn, zeta, {1.0}}};
  s.sample_rate_hz = fs;
  s.samples = static_cast<std::size_t>(correlation_times / (zeta * 2.0 * std::numbers::pi * fn) * fs);
  s.seed = seed;
  s.quantity = q;
  return simulate_ambient(s);
}

TEST(Stationarity, AmbientResponseIsStationaryAndADecayIsNot) {
  const TimeRecord a = ambient(10.0, 0.02, 200.0, 400.0, 3);
  const StationarityTest t = classify_stationarity(a.channels[0].values);
  EXPECT_TRUE(t.stationary) << t.reason;
  EXPECT_NEAR(t.kurtosis, 3.0, 0.3);

  DecaySimulation d;
  const TimeRecord decay = simulate_free_decay(d);
  EXPECT_FALSE(classify_stationarity(decay.channels[0].values).stationary);
  // A sine that hardly decays: flat level, but the kurtosis of a sine.
  std::vector<double> sine(20000);
  for (std::size_t i = 0; i < sine.size(); ++i) sine[i] = std::sin(0.1 * static_cast<double>(i));
  const StationarityTest s = classify_stationarity(sine);
  EXPECT_FALSE(s.stationary);
  EXPECT_NEAR(s.kurtosis, 1.5, 0.05);
  // Quiet noise with one impact.
  std::vector<double> impact = a.channels[0].values;
  for (std::size_t i = 5000; i < 5400; ++i) impact[i] *= 30.0;
  EXPECT_FALSE(classify_stationarity(impact).stationary);
}

// Over a grid of f_n, zeta and output quantity: both estimators within 4 reported std of the
// truth (16 checks a run: the 95 % coverage itself is measured in bench/ambient.cpp), within
// 25 % in zeta, the status ok and the kind ambient.
TEST(IdentifyAmbient, BothEstimatorsCoverTheTruthOverAGrid) {
  int seed = 10;
  for (double zeta : {0.01, 0.05}) {
    for (Quantity q : {Quantity::kDisplacement, Quantity::kVelocity}) {
      const double fn = 8.0 + 20.0 * zeta;
      const TimeRecord rec = ambient(fn, zeta, 20.0 * fn, 500.0, static_cast<std::uint64_t>(++seed), q);
      const std::size_t ch[] = {0};
      auto id = identify_ambient(rec, ch);
      ASSERT_TRUE(id) << id.error().message;
      EXPECT_EQ(id->kind, "ambient");
      EXPECT_EQ(id->status, Status::kOk);
      for (const char* m : {"whittle_psd", "random_decrement"}) {
        const Estimate* e = find(*id, m);
        ASSERT_NE(e, nullptr) << m;
        ASSERT_TRUE(e->valid) << m << ": " << e->note;
        EXPECT_LT(std::abs(e->damping_ratio - zeta), 4.0 * e->damping_ratio_std) << m << " " << zeta;
        EXPECT_LT(std::abs(e->natural_frequency_hz - fn), 4.0 * e->natural_frequency_hz_std) << m;
        EXPECT_LT(std::abs(e->damping_ratio / zeta - 1.0), 0.25) << m;
      }
      ASSERT_EQ(id->modes.size(), 1u);
    }
  }
}

// The reported standard errors against the scatter: a seeded Monte Carlo of 30 records each
// at zeta 0.02 and 0.05 (200 correlation times, 1 % measurement noise). For each estimator and
// parameter, z = (estimate - truth) / reported std: |z| < 2 for at least 80 % of the records
// (95 % nominal; 3 binomial std below it for 30 records), and the rms of z within [0.7, 1.35]
// (1 +- about 2.5 std of the rms of 30 standard normal z). The random decrement's and the
// Whittle f_n's std are widened by the factor this Monte Carlo measured (identify_ambient.cpp,
// kRdStdWidening). 100 bootstrap replicates (200 by default) keep the run short.
TEST(IdentifyAmbient, StandardErrorsMatchTheScatterInASeededMonteCarlo) {
  constexpr int kRecords = 30;
  const std::size_t ch[] = {0};
  for (double zeta : {0.02, 0.05}) {
    const double fn = 10.0;
    std::map<std::string, std::vector<std::pair<double, double>>> z;  // method -> (z_fn, z_zeta)
    for (int k = 0; k < kRecords; ++k) {
      const TimeRecord rec = ambient(fn, zeta, 200.0, 200.0, static_cast<std::uint64_t>(1000 + k));
      AmbientOptions ao;
      ao.bootstrap_replicates = 100;
      auto id = identify_ambient(rec, ch, {}, ao);
      ASSERT_TRUE(id) << id.error().message;
      for (const char* m : {"whittle_psd", "random_decrement", "recommended"}) {
        const Estimate* e = std::string(m) == "recommended" ? &id->recommended : find(*id, m);
        ASSERT_NE(e, nullptr);
        if (!e->valid) continue;
        z[m].push_back({(e->natural_frequency_hz - fn) / e->natural_frequency_hz_std,
                        (e->damping_ratio - zeta) / e->damping_ratio_std});
      }
    }
    for (const auto& [method, zs] : z) {
      ASSERT_GE(zs.size(), static_cast<std::size_t>(kRecords * 9 / 10)) << method;
      for (int which = 0; which < 2; ++which) {
        double inside = 0.0, sum2 = 0.0;
        for (const auto& [zf, zz] : zs) {
          const double v = which == 0 ? zf : zz;
          inside += std::abs(v) < 2.0 ? 1.0 : 0.0;
          sum2 += v * v;
        }
        const double n = static_cast<double>(zs.size());
        const double coverage = inside / n, rms = std::sqrt(sum2 / n);
        const char* what = which == 0 ? "f_n" : "zeta";
        std::printf("zeta %.2f %-16s %-4s coverage(2 std) %.3f rms z %.2f\n", zeta, method.c_str(), what,
                    coverage, rms);
        EXPECT_GE(coverage, 0.85) << method << " " << what << " zeta " << zeta;
        EXPECT_GT(rms, 0.7) << method << " " << what << " zeta " << zeta;
        EXPECT_LT(rms, 1.35) << method << " " << what << " zeta " << zeta;
      }
    }
  }
}

TEST(IdentifyAmbient, TooShortARecordIsSuspectOrRefusedWithTheLengthItNeeds) {
  const std::size_t ch[] = {0};
  auto suspect = identify_ambient(ambient(10.0, 0.02, 200.0, 20.0, 5), ch);
  if (suspect) {
    EXPECT_EQ(suspect->status, Status::kSuspect);
    bool says = false;
    for (const auto& w : suspect->warnings) says |= w.find("would do") != std::string::npos;
    EXPECT_TRUE(says);
  } else {
    EXPECT_NE(suspect.error().message.find("would do"), std::string::npos);
  }
  auto refused = identify_ambient(ambient(10.0, 0.02, 200.0, 4.0, 5), ch);
  if (refused) {
    EXPECT_EQ(refused->status, Status::kSuspect);
  } else {
    EXPECT_EQ(refused.error().code, ErrorCode::kNotIdentifiable);
  }
}

TEST(IdentifyAmbient, HarmonicLinesAreLeftOutAndNamed) {
  AmbientSimulation s;
  s.modes = {{10.0, 0.03, {1.0}}};
  s.sample_rate_hz = 200.0;
  s.samples = 120000;
  s.tones = {{10.7, 0.5}, {11.8, 0.3}};  // both inside the fitted band f_n (1 +- 8 zeta)
  const TimeRecord rec = simulate_ambient(s);
  const std::size_t ch[] = {0};
  auto id = identify_ambient(rec, ch);
  ASSERT_TRUE(id) << id.error().message;
  int named = 0;
  for (const auto& w : id->warnings) named += w.find("harmonic line at 10.7") != std::string::npos ||
                                             w.find("harmonic line at 11.8") != std::string::npos;
  EXPECT_EQ(named, 2);
  const Estimate* e = find(*id, "whittle_psd");
  ASSERT_NE(e, nullptr);
  EXPECT_LT(std::abs(e->damping_ratio - 0.03), 3.0 * e->damping_ratio_std);
  EXPECT_LT(std::abs(e->natural_frequency_hz - 10.0), 3.0 * e->natural_frequency_hz_std);
}

// identify_file: a stationary record is ambient by its classification; --kind sets the plan
// and the result says the option chose it, in JSON and text (free_decay: that route or its
// refusal);
// --kind impact with no force channel is a clear refusal.
TEST(IdentifyAmbient, KindOptionSetsThePlanAndIsReported) {
  const TimeRecord rec = ambient(10.0, 0.03, 200.0, 300.0, 7);
  const auto path = std::filesystem::temp_directory_path() /
                    ("sdofid-ambient-" + std::to_string(::getpid()) + ".csv");
  {
    std::ofstream out(path);
    out << "time_s,accel_g\n";
    for (std::size_t i = 0; i < rec.size(); ++i) {
      out << static_cast<double>(i) / rec.sample_rate_hz << "," << rec.channels[0].values[i] << "\n";
    }
  }
  FileOptions o;
  auto chosen = identify_file(path, o);
  ASSERT_TRUE(chosen) << chosen.error().message;
  EXPECT_EQ(chosen->kind, "ambient");
  EXPECT_EQ(chosen->kind_source, KindSource::kRecord);
  EXPECT_EQ(to_json(*chosen).find("kind_source"), std::string::npos);
  o.kind = Route::kAmbient;
  auto forced = identify_file(path, o);
  ASSERT_TRUE(forced) << forced.error().message;
  EXPECT_EQ(forced->kind, "ambient");
  EXPECT_EQ(forced->kind_source, KindSource::kOption);
  EXPECT_NE(to_json(*forced).find("\"kind_source\": \"option\""), std::string::npos);
  EXPECT_NE(format_report(*forced).find("(ambient by --kind"), std::string::npos);
  o.kind = Route::kFreeDecay;  // the decay route finds no decay in it: refused, not ambient
  auto decay = identify_file(path, o);
  EXPECT_TRUE(!decay || decay->kind == "free_decay");
  o.kind = Route::kImpact;
  auto impact = identify_file(path, o);
  ASSERT_FALSE(impact);
  EXPECT_NE(impact.error().message.find("needs a force channel"), std::string::npos);
  std::filesystem::remove(path);
}

// Two modes seen by three channels (a seeded record: 377 and 764 correlation times): `channels`
// has each channel's own, `modes` both modes from FDD / EFDD, each within the field tolerances
// (1 % f_n, 25 % zeta) and 4 reported std of the truth, with a size in each channel; the top
// level is one of the modes; the JSON carries `modes` and `channels`.
TEST(IdentifyAmbient, SeveralChannelsGiveChannelsAndFddModes) {
  AmbientSimulation s;
  s.modes = {{10.0, 0.02, {1.0, 0.6, -0.5}}, {27.0, 0.015, {0.4, -0.7, 0.8}}};
  s.sample_rate_hz = 100.0;
  s.samples = 30000;
  s.seed = 21;
  const TimeRecord rec = simulate_ambient(s);
  const std::size_t ch[] = {0, 1, 2};
  auto id = identify_ambient(rec, ch);
  ASSERT_TRUE(id) << id.error().message;
  ASSERT_EQ(id->channels.size(), 3u);
  ASSERT_EQ(id->modes.size(), 2u);
  for (std::size_t m = 0; m < 2; ++m) {
    const ModeEstimate& e = id->modes[m];
    const AmbientMode& t = s.modes[m];
    EXPECT_LT(std::abs(e.natural_frequency_hz / t.natural_frequency_hz - 1.0), 0.01) << m;
    EXPECT_LT(std::abs(e.natural_frequency_hz - t.natural_frequency_hz), 4.0 * e.natural_frequency_hz_std) << m;
    EXPECT_LT(std::abs(e.damping_ratio - t.damping_ratio), 4.0 * e.damping_ratio_std) << m;
    EXPECT_LT(std::abs(e.damping_ratio / t.damping_ratio - 1.0), 0.25) << m;
    ASSERT_EQ(e.amplitude.size(), 3u);
    // The mode's rms in each channel: the simulated unit rms times |shape|, within 25 %.
    for (std::size_t c = 0; c < 3; ++c) EXPECT_NEAR(e.amplitude[c], std::abs(t.shape[c]), 0.25 * std::abs(t.shape[c]) + 0.05) << m << c;
  }
  const double top = id->recommended.natural_frequency_hz;
  EXPECT_TRUE(std::abs(top - 10.0) < 0.1 || std::abs(top - 27.0) < 0.27) << top;
  EXPECT_EQ(id->channel, "ch1, ch2, ch3");
  const std::string json = to_json(*id);
  EXPECT_NE(json.find("\"channels\""), std::string::npos);
  EXPECT_NE(json.find("\"modes\""), std::string::npos);
}

// --window START:END: only that part is analysed (a record whose first half is a 10 Hz mode
// and whose second half a 15 Hz one gives 15 Hz in the second half's window, 10 Hz in the
// first's), and the result says which part; a window with too few samples is a clear error.
TEST(IdentifyAmbient, WindowSelectsThePartAnalysed) {
  TimeRecord rec = ambient(10.0, 0.02, 200.0, 400.0, 5);
  const TimeRecord later = ambient(15.0, 0.02, 200.0, 600.0, 6);
  const std::size_t n = rec.size();
  for (std::size_t i = 0; i < n && i < later.size(); ++i) rec.channels[0].values.push_back(later.channels[0].values[i]);
  for (std::size_t i = n; i < rec.channels[0].values.size(); ++i) rec.time_s.push_back(static_cast<double>(i) / 200.0);
  const double mid = rec.time_s[n - 1];
  const std::size_t ch[] = {0};
  IdentifyOptions o;
  o.window_s = std::pair{mid + 0.5, rec.time_s.back()};
  auto second = identify_ambient(rec, ch, o);
  ASSERT_TRUE(second) << second.error().message;
  EXPECT_NEAR(second->recommended.natural_frequency_hz, 15.0, 0.15);
  EXPECT_NEAR(second->window_start_s, mid + 0.5, 0.01);
  EXPECT_LT(second->samples, rec.size());
  o.window_s = std::pair{0.0, mid};
  auto first = identify_ambient(rec, ch, o);
  ASSERT_TRUE(first) << first.error().message;
  EXPECT_NEAR(first->recommended.natural_frequency_hz, 10.0, 0.1);
  o.window_s = std::pair{1.0, 1.01};
  auto none = identify_ambient(rec, ch, o);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("fewer than 16 samples"), std::string::npos);
}

}  // namespace
}  // namespace sdofid
