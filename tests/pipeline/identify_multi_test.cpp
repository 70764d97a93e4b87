#include "sdofid/pipeline/identify_multi.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/impact_sim.hpp"
#include "sdofid/dsp/pulse.hpp"
#include "sdofid/model/simulate.hpp"

namespace sdofid {
namespace {

const Estimate* find(const Identification& id, std::string_view method) {
  for (const auto& e : id.estimates) {
    if (e.method == method) return &e;
  }
  return nullptr;
}

// The exponential window's damping is removed exactly: a pole moved by `rate` comes back.
TEST(ImpactWindow, RemovesTheAddedDampingExactly) {
  for (const double fn : {2.0, 50.0, 900.0}) {
    for (const double zeta : {0.001, 0.02, 0.2}) {
      const double rate = 3.0 + 0.1 * fn;
      const double wn = kTwoPi * fn, sigma = zeta * wn + rate;
      const double wd = wn * std::sqrt(1 - zeta * zeta);
      const double wn2 = std::hypot(sigma, wd);
      const WindowCorrected c = remove_window_damping(wn2 / kTwoPi, sigma / wn2, rate);
      EXPECT_NEAR(c.natural_frequency_hz, fn, 1e-12 * fn);
      EXPECT_NEAR(c.damping_ratio, zeta, 1e-12);
    }
  }
}

struct ImpactCase {
  testing::Measured measured;
  const char* name;
  double fn, zeta, fs;
  std::size_t n;
};

// Hammer tests of each response quantity: the impact route's recommended estimate within 0.5 %
// and 10 % (the field tolerances), and within 4 of its standard errors; both routes ran.
TEST(IdentifyImpact, EveryQuantity) {
  const ImpactCase cases[] = {
      {testing::Measured::kAcceleration, "accel_ms2", 187.0, 0.08, 4096, 2048},
      {testing::Measured::kVelocity, "vel_mm_s", 23.7, 0.12, 2048, 2048},
      {testing::Measured::kDisplacement, "disp_m", 13.4, 0.006, 2000, 16384},
      {testing::Measured::kAcceleration, "accel_g", 219.0, 0.003, 8192, 8192},
  };
  for (const ImpactCase& c : cases) {
    testing::ImpactTest s;
    s.measured = c.measured;
    s.response_name = c.name;
    s.fn = c.fn;
    s.zeta = c.zeta;
    s.fs = c.fs;
    s.n = c.n;
    s.response_noise = 0.01 * testing::impact_envelope(s);  // 40 dB
    const TimeRecord rec = testing::simulate_impact(s);
    const RecordPlan plan = classify_record(rec);
    ASSERT_EQ(plan.kind, RecordClass::kImpact) << c.name;
    auto id = identify_impact(rec, plan);
    ASSERT_TRUE(id) << c.name << ": " << id.error().message;
    EXPECT_EQ(id->kind, "impact");
    ASSERT_NE(find(*id, "time_fit"), nullptr);
    const Estimate* frf = find(*id, "impact_frf_fit");
    ASSERT_NE(frf, nullptr) << c.name;
    const Estimate& r = id->recommended;
    EXPECT_NEAR(r.natural_frequency_hz, c.fn, 0.005 * c.fn) << c.name;
    EXPECT_NEAR(r.damping_ratio, c.zeta, 0.1 * c.zeta) << c.name;
    EXPECT_LT(std::abs(r.natural_frequency_hz - c.fn), 4 * r.natural_frequency_hz_std) << c.name;
    EXPECT_LT(std::abs(r.damping_ratio - c.zeta), 4 * r.damping_ratio_std) << c.name;
    // The FRF route too, looser (one average, the window's correction).
    EXPECT_NEAR(frf->natural_frequency_hz, c.fn, 0.01 * c.fn) << c.name;
    EXPECT_NEAR(frf->damping_ratio, c.zeta, 0.2 * c.zeta) << c.name;
  }
}

// A decay cut short by the record's end: the exponential window is applied and its damping
// removed, and the FRF estimate still finds zeta.
TEST(IdentifyImpact, ExponentialWindowWhenTheDecayOutlastsTheRecord) {
  testing::ImpactTest s;
  s.fn = 40.0;
  s.zeta = 0.004;
  s.fs = 1024;
  s.n = 1024;  // 1 s: e^{-zeta w_n T} = 0.37 at the end
  s.response_noise = 0.003 * testing::impact_envelope(s);
  const TimeRecord rec = testing::simulate_impact(s);
  auto id = identify_impact(rec, classify_record(rec));
  ASSERT_TRUE(id) << id.error().message;
  const Estimate* frf = find(*id, "impact_frf_fit");
  ASSERT_NE(frf, nullptr);
  double rate = 0.0;
  for (const auto& [k, v] : frf->numbers) {
    if (k == "window_rate_per_s") rate = v;
  }
  EXPECT_GT(rate, 0.0);
  EXPECT_NEAR(frf->natural_frequency_hz, s.fn, 0.002 * s.fn);
  EXPECT_NEAR(frf->damping_ratio, s.zeta, 0.15 * s.zeta);
}

// Two sensors on one oscillator: every channel its own numbers, the joint estimate within 4
// std of the truth and tighter than either channel's.
TEST(IdentifyResponses, JointEstimateIsTighterThanEachChannel) {
  DecaySimulation d;
  d.natural_frequency_hz = 50.0;
  d.damping_ratio = 0.02;
  d.sample_rate_hz = 1000;
  d.samples = 2000;
  d.noise_std = 0.01;
  d.channel_name = "acc_x";
  d.quantity = Quantity::kAcceleration;
  TimeRecord r = simulate_free_decay(d);
  d.seed = 7;
  d.amplitude = 0.6;
  d.phase_rad = 2.5;
  d.noise_std = 0.008;
  d.offset = 0.2;
  d.channel_name = "acc_y";
  r.channels.push_back(simulate_free_decay(d).channels[0]);
  const RecordPlan plan = classify_record(r);
  ASSERT_EQ(plan.kind, RecordClass::kMultiResponse);
  auto id = identify_responses(r, plan);
  ASSERT_TRUE(id) << id.error().message;
  ASSERT_EQ(id->channels.size(), 2u);
  EXPECT_EQ(id->recommended.method, "joint_time_fit");
  const Estimate& j = id->recommended;
  EXPECT_LT(std::abs(j.natural_frequency_hz - 50.0), 4 * j.natural_frequency_hz_std);
  EXPECT_LT(std::abs(j.damping_ratio - 0.02), 4 * j.damping_ratio_std);
  for (const auto& c : id->channels) {
    EXPECT_EQ(c.quantity, "acceleration");
    EXPECT_LT(j.natural_frequency_hz_std, c.estimate.natural_frequency_hz_std) << c.channel;
    EXPECT_LT(j.damping_ratio_std, c.estimate.damping_ratio_std) << c.channel;
  }
  ASSERT_EQ(id->modes.size(), 1u);
  EXPECT_EQ(id->modes[0].amplitude.size(), 2u);
  for (const auto& w : id->warnings) EXPECT_EQ(w.find("disagree"), std::string::npos) << w;
}

// Channels of different oscillators disagree: a warning names them.
TEST(IdentifyResponses, DisagreementIsNamed) {
  DecaySimulation d;
  d.natural_frequency_hz = 50.0;
  d.noise_std = 0.01;
  d.channel_name = "left";
  TimeRecord r = simulate_free_decay(d);
  d.natural_frequency_hz = 51.0;
  d.seed = 3;
  d.channel_name = "right";
  r.channels.push_back(simulate_free_decay(d).channels[0]);
  auto id = identify_responses(r, classify_record(r));
  ASSERT_TRUE(id) << id.error().message;
  bool named = false;
  for (const auto& w : id->warnings) {
    named |= w.find("disagree") != std::string::npos && w.find("left") != std::string::npos &&
             w.find("right") != std::string::npos;
  }
  EXPECT_TRUE(named);
}

}  // namespace
}  // namespace sdofid
