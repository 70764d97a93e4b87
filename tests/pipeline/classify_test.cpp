#include "sdofid/pipeline/classify.hpp"

#include <gtest/gtest.h>

#include "pipeline/impact_sim.hpp"
#include "sdofid/model/simulate.hpp"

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

}  // namespace
}  // namespace sdofid
