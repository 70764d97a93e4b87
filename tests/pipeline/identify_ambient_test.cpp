#include "sdofid/pipeline/ambient.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "sdofid/model/simulate.hpp"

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

}  // namespace
}  // namespace sdofid
