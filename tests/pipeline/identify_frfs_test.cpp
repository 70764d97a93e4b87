// Tests of identify_frfs and the files that hold several FRFs (issue 21, items 5 and 6): seeded
// multi-FRF tables and multi-block universal files (multi_frf_sim.hpp) through identify_file:
// every FRF in `channels`, the global fit's truth within its errors and tighter than any one
// FRF, --column / --block still pick one, a disagreement warned and suspect, two modes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "multi_frf_sim.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/pipeline/identify_multi.hpp"

namespace sdofid {
namespace {

namespace fs = std::filesystem;
using testing::MultiFrfChannel;
using testing::MultiFrfTest;

constexpr double kFn = 104.0, kZeta = 0.008;

// Three receptance FRFs of one pole, residues 1, -0.6, 0.3 (peak |H| = |G| / (2 zeta)), each
// with noise 1-2 % of the largest peak.
MultiFrfTest three_of_one_pole(std::uint64_t seed) {
  MultiFrfTest t;
  t.seed = seed;
  const double peak = 1.0 / (2.0 * kZeta);
  t.channels = {{kFn, kZeta, 1.0, 0.01 * peak},
                {kFn, kZeta, -0.6, 0.008 * peak},
                {kFn, kZeta, 0.3, 0.003 * peak}};
  return t;
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("sdofid-frfs-" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

bool has_warning(const Identification& id, const std::string& text) {
  return std::any_of(id.warnings.begin(), id.warnings.end(),
                     [&](const std::string& w) { return w.find(text) != std::string::npos; });
}

// The global fit's checks on a record of three_of_one_pole.
void expect_global_fit(const Identification& id, const std::vector<std::string>& names) {
  EXPECT_EQ(id.kind, "frf");
  EXPECT_EQ(id.recommended.method, "joint_frf_fit");
  EXPECT_EQ(id.status, Status::kOk);
  ASSERT_EQ(id.channels.size(), names.size());
  const Estimate& e = id.recommended;
  EXPECT_LT(std::abs(e.natural_frequency_hz - kFn), 4.0 * e.natural_frequency_hz_std);
  EXPECT_LT(std::abs(e.damping_ratio - kZeta), 4.0 * e.damping_ratio_std);
  EXPECT_LT(std::abs(e.natural_frequency_hz / kFn - 1.0), 1e-3);
  EXPECT_LT(std::abs(e.damping_ratio / kZeta - 1.0), 0.05);
  for (std::size_t k = 0; k < names.size(); ++k) {
    const ChannelResult& c = id.channels[k];
    EXPECT_EQ(c.channel, names[k]);
    EXPECT_EQ(c.model, "receptance");
    EXPECT_GT(c.estimate.natural_frequency_hz_std, e.natural_frequency_hz_std) << c.channel;
    EXPECT_GT(c.estimate.damping_ratio_std, e.damping_ratio_std) << c.channel;
    EXPECT_LT(std::abs(c.estimate.natural_frequency_hz - kFn), 4.0 * c.estimate.natural_frequency_hz_std);
  }
  ASSERT_EQ(id.modes.size(), 1u);
  ASSERT_EQ(id.modes[0].residue.size(), names.size());
  const double truth[] = {1.0, -0.6, 0.3};
  for (std::size_t k = 0; k < names.size(); ++k) {
    // G of the receptance shape: the residues' signs and sizes, within 5 %.
    EXPECT_NEAR(id.modes[0].residue[k].real(), truth[k], 0.05 * std::abs(truth[k])) << k;
  }
}

TEST(IdentifyFrfs, EveryFrfOfATableAndTheGlobalFit) {
  TempDir dir;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto frfs = testing::multi_frf_records(three_of_one_pole(seed));
    const fs::path file = dir.path / "table.csv";
    testing::write_multi_frf_csv(frfs, file);
    const auto id = identify_file(file, {});
    ASSERT_TRUE(id.has_value()) << id.error().message;
    SCOPED_TRACE(seed);
    expect_global_fit(*id, {"H1", "H2", "H3"});
  }
}

TEST(IdentifyFrfs, EveryBlockOfAUniversalFileNamedByItsResponse) {
  TempDir dir;
  for (bool binary : {false, true}) {
    const auto frfs = testing::multi_frf_records(three_of_one_pole(7));
    const fs::path file = dir.path / "blocks.uff";
    ASSERT_TRUE(testing::write_multi_frf_uff(frfs, file, binary));
    const auto id = identify_file(file, {});
    ASSERT_TRUE(id.has_value()) << id.error().message;
    SCOPED_TRACE(binary);
    expect_global_fit(*id, {"2:+Z", "3:+Z", "4:+Z"});
  }
}

TEST(IdentifyFrfs, ColumnAndBlockStillPickOne) {
  TempDir dir;
  const auto frfs = testing::multi_frf_records(three_of_one_pole(4));
  testing::write_multi_frf_csv(frfs, dir.path / "t.csv");
  ASSERT_TRUE(testing::write_multi_frf_uff(frfs, dir.path / "t.uff"));
  FileOptions o;
  o.column = "H2";
  const auto a = identify_file(dir.path / "t.csv", o);
  ASSERT_TRUE(a.has_value()) << a.error().message;
  EXPECT_TRUE(a->channels.empty());
  EXPECT_EQ(a->recommended.method, "frf_fit");
  EXPECT_EQ(a->channel, "H2");
  FileOptions b;
  b.block = 3;
  const auto c = identify_file(dir.path / "t.uff", b);
  ASSERT_TRUE(c.has_value()) << c.error().message;
  EXPECT_TRUE(c->channels.empty());
  EXPECT_EQ(c->recommended.method, "frf_fit");
}

TEST(IdentifyFrfs, AnFrfOfAnotherPoleIsNamedAndTheResultSuspect) {
  // H3 from a pole 1 % higher: 20+ of its standard errors away, within the same mode's 5 %.
  MultiFrfTest t = three_of_one_pole(5);
  t.channels[2].fn = kFn * 1.01;
  const auto frfs = testing::multi_frf_records(t);
  const auto id = identify_frfs(frfs);
  ASSERT_TRUE(id.has_value()) << id.error().message;
  EXPECT_EQ(id->status, Status::kSuspect);
  EXPECT_NE(std::find(id->suspicions.begin(), id->suspicions.end(), Suspicion::kChannelsDisagree),
            id->suspicions.end());
  EXPECT_TRUE(has_warning(*id, "the channels H1 and H3 disagree"));
  EXPECT_TRUE(has_warning(*id, "the channels H2 and H3 disagree"));
  EXPECT_FALSE(has_warning(*id, "the channels H1 and H2 disagree"));
  EXPECT_TRUE(has_warning(*id, "disagree with one shared pole"));
  // The widened joint std covers the spread of the channels' own poles.
  const double spread = 0.01 * kFn;
  EXPECT_GT(3.0 * id->recommended.natural_frequency_hz_std, 0.2 * spread);
}

TEST(IdentifyFrfs, AgreeingFrfsAreNotSuspect) {
  int suspect = 0;
  for (std::uint64_t seed = 11; seed <= 20; ++seed) {
    const auto id = identify_frfs(testing::multi_frf_records(three_of_one_pole(seed)));
    ASSERT_TRUE(id.has_value());
    suspect += id->status == Status::kSuspect ? 1 : 0;
  }
  EXPECT_LE(suspect, 1);  // the chi^2 test's 0.1 % and the pairs' 0.3 % each: rarely
}

TEST(IdentifyFrfs, TwoModesEachFromTheFrfsThatShowIt) {
  // Four FRFs over 0-250 Hz with modes at 60 and 150 Hz, two dominated by each: both modes,
  // sorted, each within its tolerance, in every channel's modes; the top level is one of them.
  MultiFrfTest t;
  t.f_max_hz = 250.0;
  t.lines = 1001;
  const double z1 = 0.01, z2 = 0.006;
  const double p1 = 1.0 / (2.0 * z1);
  t.channels = {{60.0, z1, 1.0, 0.01 * p1, 150.0, z2, 0.3},
                {60.0, z1, -0.8, 0.01 * p1, 150.0, z2, 0.2},
                {60.0, z1, 0.2, 0.01 * p1, 150.0, z2, -1.5},
                {60.0, z1, 0.3, 0.01 * p1, 150.0, z2, 1.2}};
  const auto id = identify_frfs(testing::multi_frf_records(t));
  ASSERT_TRUE(id.has_value()) << id.error().message;
  ASSERT_EQ(id->modes.size(), 2u);
  const double truth_f[] = {60.0, 150.0}, truth_z[] = {z1, z2};
  for (std::size_t m = 0; m < 2; ++m) {
    EXPECT_LT(std::abs(id->modes[m].natural_frequency_hz / truth_f[m] - 1.0), 2e-3) << m;
    EXPECT_LT(std::abs(id->modes[m].damping_ratio / truth_z[m] - 1.0), 0.1) << m;
    EXPECT_LT(std::abs(id->modes[m].natural_frequency_hz - truth_f[m]), 4.0 * id->modes[m].natural_frequency_hz_std) << m;
    EXPECT_EQ(id->modes[m].residue.size(), 4u);
  }
  for (const ChannelResult& c : id->channels) EXPECT_EQ(c.modes.size(), 2u) << c.channel;
  EXPECT_TRUE(std::abs(id->recommended.natural_frequency_hz - 60.0) < 1.0 ||
              std::abs(id->recommended.natural_frequency_hz - 150.0) < 1.0);
  EXPECT_TRUE(has_warning(*id, "hold 2 modes"));
}

}  // namespace
}  // namespace sdofid
