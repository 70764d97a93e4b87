// read_mat / select_mat_record and the MAT-file route: v5 and v7.3 files written here with
// libmatio (tests/io/mat_writer.hpp) from seeded simulated decays, read back and identified;
// the variables found by name and shape, --variable, and one malformed file per failure class
// with its exit code.
#include "sdofid/io/mat.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "io/mat_writer.hpp"
#include "sdofid/model/simulate.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid::test {
namespace {

namespace fs = std::filesystem;

constexpr double kFn = 41.0, kZeta = 0.015, kFs = 1000.0;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("sdofid-mat-" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

// An acceleration decay at 41 Hz, zeta 0.015, 1000 Hz, 50 dB SNR (seed 11).
TimeRecord decay(std::uint64_t seed = 11) {
  DecaySimulation s;
  s.natural_frequency_hz = kFn;
  s.damping_ratio = kZeta;
  s.sample_rate_hz = kFs;
  s.samples = 2000;
  s.pretrigger_samples = 50;
  s.quantity = Quantity::kAcceleration;
  s.amplitude = 3.0;
  s.noise_std = 3.0 * 0.00316;
  s.seed = seed;
  return simulate_free_decay(s);
}

std::vector<double> scaled(const std::vector<double>& v, double k) {
  std::vector<double> out(v);
  for (double& x : out) x *= k;
  return out;
}

void expect_truth(const Expected<Identification>& id, const std::string& what) {
  ASSERT_TRUE(id) << what << ": " << id.error().to_string();
  EXPECT_NEAR(id->recommended.natural_frequency_hz / kFn, 1.0, 2e-3) << what;
  EXPECT_NEAR(id->recommended.damping_ratio / kZeta, 1.0, 0.08) << what;
}

bool warned(const Identification& id, const std::string& text) {
  for (const auto& w : id.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

class MatFiles : public ::testing::TestWithParam<mat_ft> {};

TEST_P(MatFiles, TimeVectorAndSignalAreFoundAndIdentified) {
  TempDir dir;
  const TimeRecord sim = decay();
  const fs::path p = dir.path / "decay.mat";
  ASSERT_TRUE(write_mat(p,
                        {MatVar{"note", 0, 0, {}, MAT_C_CHAR, "bench test 3"},
                         column_var("t", sim.time_s), column_var("acc", sim.channels[0].values),
                         scalar_var("mass", 2.0)},
                        GetParam()));
  auto r = read_mat(p);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->version, GetParam() == MAT_FT_MAT73 ? "MAT-file v7.3 (HDF5)" : "MAT-file v5");
  ASSERT_EQ(r->record.channels.size(), 1u);
  EXPECT_EQ(r->record.channels[0].name, "acc");
  EXPECT_DOUBLE_EQ(r->record.sample_rate_hz, kFs);
  EXPECT_EQ(r->record.channels[0].values, sim.channels[0].values);
  const std::string d = r->describe();
  EXPECT_NE(d.find("time from the time vector 't'"), std::string::npos) << d;
  EXPECT_NE(d.find("note (char)"), std::string::npos) << d;
  EXPECT_NE(d.find("mass (1x1) (a scalar)"), std::string::npos) << d;
  auto id = identify_file(p, FileOptions{});
  expect_truth(id, "t + acc");
  EXPECT_TRUE(warned(*id, "read as MATLAB MAT-file")) << id->warnings.front();
}

TEST_P(MatFiles, RateScalarRowVectorsStructsAndMatrices) {
  TempDir dir;
  const TimeRecord sim = decay();
  const auto& a = sim.channels[0].values;
  // A sample rate and a row vector; single precision.
  MatVar x = row_var("x", a);
  x.cls = MAT_C_SINGLE;
  ASSERT_TRUE(write_mat(dir.path / "fs_row.mat", {scalar_var("Fs", kFs), x}, GetParam()));
  expect_truth(identify_file(dir.path / "fs_row.mat", FileOptions{}), "Fs + single row");
  // A sample interval and a 2 x N matrix of two channels (rows).
  std::vector<double> two(2 * a.size());
  for (std::size_t i = 0; i < a.size(); ++i) two[2 * i] = a[i], two[2 * i + 1] = -0.5 * a[i];
  ASSERT_TRUE(write_mat(dir.path / "rows.mat", {scalar_var("dt", 1.0 / kFs), MatVar{"Y", 2, a.size(), two}},
                        GetParam()));
  auto rows = read_mat(dir.path / "rows.mat");
  ASSERT_TRUE(rows) << rows.error().to_string();
  ASSERT_EQ(rows->record.channels.size(), 2u);
  EXPECT_EQ(rows->record.channels[1].name, "Y(2,:)");
  EXPECT_DOUBLE_EQ(rows->record.channels[1].values[300], -0.5 * a[300]);
  EXPECT_NEAR(rows->record.sample_rate_hz, kFs, 1e-9);
  // data = [t y]: the first column is the time.
  std::vector<double> ty(sim.time_s);
  ty.insert(ty.end(), a.begin(), a.end());
  ASSERT_TRUE(write_mat(dir.path / "ty.mat", {MatVar{"data", a.size(), 2, ty}}, GetParam()));
  auto tyr = read_mat(dir.path / "ty.mat");
  ASSERT_TRUE(tyr) << tyr.error().to_string();
  EXPECT_EQ(tyr->time_from, "the first column of 'data'");
  expect_truth(identify_file(dir.path / "ty.mat", FileOptions{}), "data = [t y]");
  // A struct of them, in ms; integer counts.
  MatVar counts = column_var("vel", scaled(a, 3000.0));
  for (double& v : counts.values) v = std::round(v);
  counts.cls = MAT_C_INT16;
  ASSERT_TRUE(write_mat(dir.path / "struct.mat",
                        {struct_var("run", {column_var("time_ms", scaled(sim.time_s, 1e3)), counts})},
                        GetParam()));
  auto st = read_mat(dir.path / "struct.mat");
  ASSERT_TRUE(st) << st.error().to_string();
  EXPECT_EQ(st->record.channels[0].name, "vel");
  EXPECT_NEAR(st->record.sample_rate_hz, kFs, 1e-6);
  expect_truth(identify_file(dir.path / "struct.mat", FileOptions{}), "struct, ms, int16");
}

INSTANTIATE_TEST_SUITE_P(V5AndV73, MatFiles, ::testing::Values(MAT_FT_MAT5, MAT_FT_MAT73),
                         [](const auto& info) { return info.param == MAT_FT_MAT73 ? "v73" : "v5"; });

TEST(Mat, VariableChoosesAmongStructsAndSignals) {
  TempDir dir;
  const TimeRecord one = decay(11), two = decay(12);
  const fs::path p = dir.path / "runs.mat";
  ASSERT_TRUE(write_mat(p, {struct_var("run1", {column_var("t", one.time_s), column_var("acc", one.channels[0].values)}),
                            struct_var("run2", {scalar_var("fs", kFs), column_var("acc", two.channels[0].values),
                                                column_var("force", scaled(two.channels[0].values, 0.1))})}));
  auto both = read_mat(p);
  ASSERT_FALSE(both);
  EXPECT_EQ(both.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(both.error().message.find("several structs hold signals (run1, run2): choose one with --variable"),
            std::string::npos) << both.error().message;
  FileOptions o;
  o.variable = "run1";
  expect_truth(identify_file(p, o), "--variable run1");
  auto r2 = read_mat(p, MatOptions{"run2.acc", {}});
  ASSERT_TRUE(r2) << r2.error().to_string();
  ASSERT_EQ(r2->record.channels.size(), 1u);
  EXPECT_NE(r2->describe().find("run2.force (not the --variable)"), std::string::npos) << r2->describe();
  for (const auto& [name, says] : {std::pair{"nope", "no such numeric variable or struct in the file; it holds run1.t (2050x1)"},
                                   std::pair{"run1.t", "'run1.t' is the record's time vector, not a signal"},
                                   std::pair{"run2.fs", "'run2.fs' is the record's sample rate"}}) {
    auto r = read_mat(p, MatOptions{name, {}});
    ASSERT_FALSE(r) << name;
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument) << name;
    EXPECT_NE(r.error().message.find(says), std::string::npos) << r.error().message;
    EXPECT_EQ(r.error().file, p.string());
  }
  const CliRun cli = run_cli({p.string(), "--variable", "run2.acc", "-q"});
  EXPECT_EQ(cli.exit_code, 0) << cli.err;
  EXPECT_NE(cli.out.find("read as MATLAB MAT-file v5: 1 channel(s) (acc) from run2.acc (2050x1)"),
            std::string::npos) << cli.out;
  const CliRun bad = run_cli({p.string()});
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("runs.mat"), std::string::npos) << bad.err;
}

// Signals without a time vector or a rate: --fs gives it; without it, an error asking for it.
TEST(Mat, NoRateNeedsFs) {
  TempDir dir;
  const TimeRecord sim = decay();
  const fs::path p = dir.path / "bare.mat";
  ASSERT_TRUE(write_mat(p, {column_var("y", sim.channels[0].values)}));
  auto none = read_mat(p);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(none.error().message.find("give the sample rate (--fs)"), std::string::npos);
  FileOptions o;
  o.sample_rate_hz = kFs;
  auto id = identify_file(p, o);
  expect_truth(id, "--fs");
  EXPECT_FALSE(warned(*id, "--fs does not apply"));
  ASSERT_TRUE(write_mat(dir.path / "with_fs.mat", {scalar_var("fs", kFs), column_var("y", sim.channels[0].values)}));
  auto stated = identify_file(dir.path / "with_fs.mat", o);
  ASSERT_TRUE(stated);
  EXPECT_TRUE(warned(*stated, "--fs does not apply: the MAT-file's 'fs' (1000 Hz) states the sample rate"));
}

// One malformed file per failure class: the message names the file and the variable, and the
// CLI exits with the documented code (4 malformed, 3 unreadable, 2 a bad choice).
TEST(Mat, MalformedFilesAreRefusedWithTheirExitCode) {
  TempDir dir;
  const TimeRecord sim = decay();
  const auto& a = sim.channels[0].values;
  std::vector<double> back = sim.time_s;
  std::swap(back[700], back[701]);
  std::vector<double> big(a.size() * 70, 0.5);
  struct Case {
    std::string file;
    std::vector<MatVar> vars;
    const char* says;
    int exit_code;
  };
  MatVar z = column_var("acc", a);
  z.complex = true;
  const std::vector<Case> cases{
      {"backwards.mat", {column_var("t", back), column_var("acc", a)}, "'t', element 702: ", 4},
      {"disagree.mat", {column_var("t", sim.time_s), scalar_var("fs", 1200.0), column_var("acc", a)},
       "the time vector 't' gives 1000 Hz, 'fs' states 1200 Hz", 4},
      {"text_only.mat", {MatVar{"name", 0, 0, {}, MAT_C_CHAR, "no data"}}, "no numeric vector or matrix", 4},
      {"complex.mat", {scalar_var("fs", kFs), z}, "no numeric vector or matrix to read as a signal; the file holds fs (1x1)", 4},
      {"short.mat", {scalar_var("fs", kFs), column_var("acc", {1, 2, 3})}, "too few rows", 4},
      {"image.mat", {scalar_var("fs", kFs), MatVar{"img", a.size(), 70, big}}, "no array of a record's shape (a vector, or an N x k matrix of at most 64 channels); the file holds fs (1x1), img (2050x70)", 4},
      {"lengths.mat", {column_var("t", sim.time_s), column_var("acc", {1, 2, 3, 4})}, "no signal of 2050 samples", 4},
  };
  for (const Case& c : cases) {
    const fs::path p = dir.path / c.file;
    ASSERT_TRUE(write_mat(p, c.vars)) << c.file;
    auto r = read_mat(p);
    ASSERT_FALSE(r) << c.file;
    EXPECT_NE(r.error().message.find(c.says), std::string::npos) << c.file << ": " << r.error().message;
    const CliRun run = run_cli({p.string()});
    EXPECT_EQ(run.exit_code, c.exit_code) << c.file << ": " << run.err;
    EXPECT_NE(run.err.find(c.file), std::string::npos) << run.err;
  }
  std::ofstream(dir.path / "garbage.mat") << "MATLAB 5.0 MAT-file, but then nothing else of the kind";
  const CliRun garbage = run_cli({(dir.path / "garbage.mat").string()});
  EXPECT_EQ(garbage.exit_code, 4) << garbage.err;
  EXPECT_NE(garbage.err.find("garbage.mat: not a MAT-file libmatio can read"), std::string::npos) << garbage.err;
  EXPECT_EQ(run_cli({(dir.path / "missing.mat").string()}).exit_code, 3);
  auto missing = read_mat(dir.path / "missing.mat");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kIo);
}

// The selection alone (no file): an N x k matrix is k channels; a wide matrix of many
// columns is not a record.
TEST(Mat, SelectionByShape) {
  std::vector<double> v(3 * 100);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::sin(0.1 * static_cast<double>(i));
  auto r = select_mat_record({MatArray{"fs", 1, 1, {500.0}}, MatArray{"acc", 100, 3, v}}, {}, {}, "m.mat");
  ASSERT_TRUE(r) << r.error().to_string();
  ASSERT_EQ(r->record.channels.size(), 3u);
  EXPECT_EQ(r->record.channels[2].name, "acc(:,3)");
  EXPECT_DOUBLE_EQ(r->record.channels[2].values[5], v[205]);
  EXPECT_DOUBLE_EQ(r->record.sample_rate_hz, 500.0);
}

}  // namespace
}  // namespace sdofid::test
