#include "sdofid/pipeline/classify.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "pipeline/impact_sim.hpp"
#include "sdofid/model/simulate.hpp"
#include "sdofid/pipeline/ambient.hpp"

namespace sdofid {
namespace {

struct Named {
  const char* name;
  std::optional<ChannelRole> role;
  MeasuredQuantity quantity;
};

// Names as acquisition software writes them (the field cases' dialects and more).
TEST(Classify, NamesAndUnits) {
  using Q = MeasuredQuantity;
  const Named cases[] = {
      {"force_N", ChannelRole::kForce, Q::kForce},
      {"Hammer (N)", ChannelRole::kForce, Q::kForce},
      {"F", ChannelRole::kForce, Q::kForce},
      {"hammer_force_N", ChannelRole::kForce, Q::kForce},
      {"Kraft [kN]", ChannelRole::kForce, Q::kForce},
      {"load_lbf", ChannelRole::kForce, Q::kForce},
      {"ch1_excitation", ChannelRole::kForce, Q::kForce},
      {"ch2_response", ChannelRole::kResponse, Q::kUnknown},
      {"accel_g", std::nullopt, Q::kAcceleration},
      {"Accel 1 (m/s^2)", std::nullopt, Q::kAcceleration},
      {"a [m/s\xc2\xb2]", std::nullopt, Q::kAcceleration},
      {"accel_ms2", std::nullopt, Q::kAcceleration},
      {"ch2_g", std::nullopt, Q::kAcceleration},
      {"acc_x", std::nullopt, Q::kAcceleration},
      {"Velocity (mm/s)", std::nullopt, Q::kVelocity},
      {"v [m/s]", std::nullopt, Q::kVelocity},
      {"Displacement (mm)", std::nullopt, Q::kDisplacement},
      {"disp_um", std::nullopt, Q::kDisplacement},
      {"x [\xc2\xb5m]", std::nullopt, Q::kDisplacement},
      {"base_accel_ms2", ChannelRole::kBase, Q::kAcceleration},
      {"voltage_V", std::nullopt, Q::kUnknown},
      {"column 2", std::nullopt, Q::kUnknown},
  };
  for (const Named& c : cases) {
    const NameClass nc = classify_name(c.name);
    EXPECT_EQ(nc.role, c.role) << c.name;
    EXPECT_EQ(nc.quantity, c.quantity) << c.name;
  }
}

TEST(Classify, NamedHammerTestIsAnImpact) {
  testing::ImpactTest s;
  s.response_noise = 0.01;
  const RecordPlan p = classify_record(testing::simulate_impact(s));
  EXPECT_EQ(p.kind, RecordClass::kImpact);
  ASSERT_TRUE(p.input);
  EXPECT_EQ(*p.input, 0u);
  ASSERT_EQ(p.responses.size(), 1u);
  EXPECT_EQ(p.channels[1].quantity, MeasuredQuantity::kAcceleration);
  EXPECT_EQ(p.channels[0].role_source, RoleSource::kName);
}

// A force channel whose name says nothing is found by its shape, also second in the file.
TEST(Classify, UnnamedPulseIsTheForce) {
  testing::ImpactTest s;
  s.force_name = "ch2";
  s.response_name = "ch1";
  s.response_noise = 0.01;
  TimeRecord r = testing::simulate_impact(s);
  std::swap(r.channels[0], r.channels[1]);
  const RecordPlan p = classify_record(r);
  EXPECT_EQ(p.kind, RecordClass::kImpact);
  ASSERT_TRUE(p.input);
  EXPECT_EQ(*p.input, 1u);
  EXPECT_EQ(p.channels[1].role_source, RoleSource::kShape);
  EXPECT_EQ(p.responses, std::vector<std::size_t>{0});
}

TEST(Classify, SweepStaysASweep) {
  SweepSimulation s;
  s.output_noise_std = 0.001;
  const RecordPlan p = classify_record(simulate_sweep(s));
  EXPECT_EQ(p.kind, RecordClass::kSweep);
  ASSERT_TRUE(p.input);
  EXPECT_EQ(*p.input, 0u);
  EXPECT_EQ(classify_shape(simulate_sweep(s).channels[0].values, s.sample_rate_hz),
            SignalShape::kStationary);
}

TEST(Classify, TwoDecaysAreTwoResponses) {
  DecaySimulation d;
  d.noise_std = 0.01;
  d.channel_name = "ch1";
  TimeRecord r = simulate_free_decay(d);
  d.seed = 2;
  d.amplitude = 0.5;
  d.phase_rad = 2.0;
  d.channel_name = "ch2";
  r.channels.push_back(simulate_free_decay(d).channels[0]);
  const RecordPlan p = classify_record(r);
  EXPECT_EQ(p.kind, RecordClass::kMultiResponse);
  EXPECT_FALSE(p.input);
  EXPECT_EQ(p.responses.size(), 2u);
}

AmbientSimulation stationary_response(std::size_t channels, std::uint64_t seed) {
  AmbientSimulation a;
  a.modes = {{12.0, 0.03, std::vector<double>(channels, 1.0)}};
  for (std::size_t c = 0; c < channels; ++c) a.modes[0].shape[c] = 1.0 - 0.3 * static_cast<double>(c);
  a.samples = 40000;  // 200 s at 200 Hz: 450 correlation times
  a.seed = seed;
  return a;
}

// Stationary response (no decay, no impact, no input) is the ambient route: one channel,
// three unnamed, or two named as responses; two unnamed stay the legacy sweep.
TEST(Classify, StationaryResponseIsAmbient) {
  EXPECT_EQ(classify_record(simulate_ambient(stationary_response(1, 1))).kind, RecordClass::kAmbient);
  const RecordPlan three = classify_record(simulate_ambient(stationary_response(3, 2)));
  EXPECT_EQ(three.kind, RecordClass::kAmbient);
  EXPECT_EQ(three.responses.size(), 3u);
  EXPECT_FALSE(three.input);
  TimeRecord two = simulate_ambient(stationary_response(2, 3));
  EXPECT_EQ(classify_record(two).kind, RecordClass::kSweep);
  two.channels[0].name = "accel_1 [g]";
  two.channels[1].name = "accel_2 [g]";
  EXPECT_EQ(classify_record(two).kind, RecordClass::kAmbient);
  two.channels[0].name = "force [N]";
  EXPECT_EQ(classify_record(two).kind, RecordClass::kSweep);
}

// Decays are never ambient: one that rings through the record (its envelope falls to 30 %, the
// level of each block below the one before) and a short one in a long noisy record (the shared
// case decay_low_snr's shape: 4 s of an 8 dB decay in 20 s).
TEST(Classify, DecaysThatLookStationaryAreNotAmbient) {
  DecaySimulation ring;
  ring.natural_frequency_hz = 50.0;
  ring.samples = 10000;
  ring.damping_ratio = std::log(1.0 / 0.3) / (2.0 * std::numbers::pi * 50.0 * 10.0);
  ring.noise_std = 0.01;
  const RecordPlan p = classify_record(simulate_free_decay(ring));
  EXPECT_EQ(p.kind, RecordClass::kFreeDecay);
  const StationarityTest t = classify_stationarity(simulate_free_decay(ring).channels[0].values);
  EXPECT_LT(t.block_trend_tau, -0.9);
  EXPECT_GT(t.kurtosis, 2.0);  // within the kurtosis band: the trend rule is what decides
  EXPECT_GT(t.trend_ratio, 1.0 / 3.0);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    DecaySimulation low;
    low.natural_frequency_hz = 22.0;
    low.damping_ratio = 0.008;
    low.samples = 20000;
    low.noise_std = std::pow(10.0, -8.0 / 20.0);
    low.seed = seed;
    const TimeRecord r = simulate_free_decay(low);
    const StationarityTest s = classify_stationarity(r.channels[0].values);
    EXPECT_LT(s.loudest_block_ratio, 3.0) << seed;  // so the outlier rule is what decides
    EXPECT_FALSE(s.stationary) << seed << ": loudest block " << s.loudest_block_sigmas << " robust std";
    EXPECT_EQ(classify_record(r).kind, RecordClass::kFreeDecay) << seed;
  }
}

}  // namespace
}  // namespace sdofid
