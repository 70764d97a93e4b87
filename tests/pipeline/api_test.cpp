// The C++ API on samples in memory (sdofid/pipeline/api.hpp): the same numbers as the file route and
// the CLI, errors with the offending index, and concurrent calls.
#include "sdofid/pipeline/api.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.hpp"
#include "sdofid/io/csv.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/output/report.hpp"
#include "sdofid/model/simulate.hpp"

namespace sdofid {
namespace {

using test::run_cli;
using test::samples;

Table load(const std::string& path) {
  auto t = read_csv(path);
  EXPECT_TRUE(t.has_value()) << (t ? "" : t.error().to_string());
  return t ? *t : Table{};
}

std::string json_of(const Expected<Identification>& id) {
  return id ? to_json(*id) : "error: " + id.error().to_string();
}

// A scratch file, removed at the end of the test.
struct TempFile {
  std::filesystem::path path;
  explicit TempFile(const std::string& name)
      : path(std::filesystem::temp_directory_path() /
             ("sdofid-api-" + std::to_string(::getpid()) + "-" + name)) {}
  ~TempFile() { std::filesystem::remove(path); }
};

void write_columns(const std::filesystem::path& p, const std::string& header,
                   const std::vector<std::vector<double>>& cols) {
  std::ofstream out(p);
  if (!header.empty()) out << header << "\n";
  char buf[32];
  for (std::size_t r = 0; r < cols.front().size(); ++r) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      std::snprintf(buf, sizeof buf, "%.17g", cols[c][r]);
      out << (c ? "," : "") << buf;
    }
    out << "\n";
  }
}

TEST(ApiDecay, TimeStampsGiveTheCliJson) {
  const std::string path = samples("decay_light.csv");
  const Table t = load(path);
  ASSERT_EQ(t.columns.size(), 2u);
  DecayDataOptions o;
  o.name = t.names[1];
  o.source = path;
  const auto id = identify_decay_data(t.columns[0], t.columns[1], o);
  ASSERT_TRUE(id) << id.error().to_string();
  // decay_light.truth.json: f_n = 12.5 Hz, zeta = 0.01 (30 dB): the estimate is near it...
  EXPECT_NEAR(id->recommended.natural_frequency_hz, 12.5, 0.01);
  EXPECT_NEAR(id->recommended.damping_ratio, 0.01, 0.001);
  // ...and is, number for number, what `sdof-id --json FILE` prints.
  const auto cli = run_cli({"--json", path});
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  EXPECT_EQ(to_json(*id) + "\n", cli.out);
}

TEST(ApiDecay, SampleRateGivesTheSameAsAFileWithFs) {
  DecaySimulation s;
  s.natural_frequency_hz = 23.0;
  s.damping_ratio = 0.03;
  s.sample_rate_hz = 800.0;
  s.samples = 1200;
  s.noise_std = 0.01;
  s.offset = 0.2;
  s.seed = 7;
  const TimeRecord rec = simulate_free_decay(s);
  const std::vector<double>& x = rec.channels.back().values;

  DecayDataOptions o;
  o.name = "column 1";  // the name a headerless file gives its column
  const auto id = identify_decay_data(x, 800.0, o);
  ASSERT_TRUE(id) << id.error().to_string();
  EXPECT_NEAR(id->recommended.natural_frequency_hz, 23.0, 0.02);
  EXPECT_NEAR(id->recommended.damping_ratio, 0.03, 0.002);
  EXPECT_EQ(id->samples, x.size());
  EXPECT_DOUBLE_EQ(id->sample_rate_hz, 800.0);

  TempFile f("fs.csv");
  write_columns(f.path, "", {x});
  FileOptions fo;
  fo.sample_rate_hz = 800.0;
  auto from_file = identify_file(f.path, fo);
  ASSERT_TRUE(from_file) << from_file.error().to_string();
  from_file->source.clear();
  EXPECT_EQ(to_json(*id), to_json(*from_file));
}

TEST(ApiDecay, OptionsReachTheIdentification) {
  const Table t = load(samples("decay_light.csv"));
  DecayDataOptions o;
  o.identify.mass_kg = 2.0;
  o.identify.band = Band{5.0, 20.0};
  const auto id = identify_decay_data(t.columns[0], t.columns[1], o);
  ASSERT_TRUE(id) << id.error().to_string();
  ASSERT_TRUE(id->physical.has_value());
  const double wn = kTwoPi * id->recommended.natural_frequency_hz;
  EXPECT_NEAR(id->physical->stiffness_n_per_m, 2.0 * wn * wn, 1e-9 * 2.0 * wn * wn);
  ASSERT_TRUE(id->band.has_value());
  EXPECT_DOUBLE_EQ(id->band->low_hz, 5.0);
  EXPECT_EQ(id->channel, "response");
}

TEST(ApiDecay, BadInputIsAnErrorWithTheIndex) {
  std::vector<double> x(100, 0.0), t(100);
  for (std::size_t i = 0; i < x.size(); ++i) {
    t[i] = i * 0.01;
    x[i] = std::exp(-0.5 * t[i]) * std::cos(kTwoPi * 5.0 * t[i]);
  }
  auto e = identify_decay_data(x, 0.0);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, ErrorCode::kInvalidArgument);
  e = identify_decay_data(std::span<const double>(x).first(5), 100.0);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, ErrorCode::kMalformedInput);
  EXPECT_NE(e.error().message.find("too few"), std::string::npos) << e.error().message;

  std::vector<double> bad = x;
  bad[37] = std::nan("");
  e = identify_decay_data(bad, 100.0);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, ErrorCode::kMalformedInput);
  EXPECT_NE(e.error().message.find("samples[37]"), std::string::npos) << e.error().message;

  e = identify_decay_data(t, std::span<const double>(x).first(99));
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, ErrorCode::kInvalidArgument);

  std::vector<double> tb = t;
  tb[42] = tb[41];
  e = identify_decay_data(tb, x);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, ErrorCode::kMalformedInput);
  EXPECT_NE(e.error().message.find("time_s[42]"), std::string::npos) << e.error().message;
  EXPECT_EQ(e.error().line, 0u);  // no file: the index is in the message

  tb = t;
  tb[60] += 0.006;  // 0.6 samples off the grid
  e = identify_decay_data(tb, x);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("not uniform"), std::string::npos) << e.error().message;
  EXPECT_NE(e.error().message.find("time_s[60]"), std::string::npos) << e.error().message;

  DecayDataOptions loose;
  loose.max_jitter_samples = 1.0;
  EXPECT_TRUE(identify_decay_data(tb, x, loose)) << "jitter within the given tolerance";
}

std::vector<std::complex<double>> complex_of(const Table& t, std::size_t re, std::size_t im) {
  std::vector<std::complex<double>> h(t.rows());
  for (std::size_t k = 0; k < h.size(); ++k) h[k] = {t.columns[re][k], t.columns[im][k]};
  return h;
}

TEST(ApiFrf, ComplexTableGivesTheFileJson) {
  const std::string path = samples("frf_accelerance_reim.csv");
  const Table t = load(path);
  ASSERT_EQ(t.columns.size(), 4u);  // frequency_hz,H_re,H_im,coherence
  FrfDataOptions o;
  o.identify.model = FrfModel::kAccelerance;
  o.source = path;
  const auto id = identify_frf_data(t.columns[0], complex_of(t, 1, 2), t.columns[3], o);
  ASSERT_TRUE(id) << id.error().to_string();
  EXPECT_EQ(id->kind, "frf");
  // frf_accelerance_reim.truth.json: f_n = 80 Hz, zeta = 0.05.
  EXPECT_NEAR(id->recommended.natural_frequency_hz, 80.0, 0.8);
  EXPECT_NEAR(id->recommended.damping_ratio, 0.05, 0.005);
  const auto cli = run_cli({"--json", "--model", "accelerance", path});
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  EXPECT_EQ(to_json(*id) + "\n", cli.out);

  // Without the coherence: still identified, and the coherence is not made up.
  const auto no_coh = identify_frf_data(t.columns[0], complex_of(t, 1, 2), {}, o);
  ASSERT_TRUE(no_coh) << no_coh.error().to_string();
  EXPECT_NEAR(no_coh->recommended.natural_frequency_hz, 80.0, 0.8);
}

TEST(ApiFrf, MagnitudeOnlyGivesTheFileResult) {
  const Table t = load(samples("frf_receptance.csv"));  // frequency_hz,magnitude,phase_deg
  const auto id = identify_frf_magnitude_data(t.columns[0], t.columns[1]);
  ASSERT_TRUE(id) << id.error().to_string();
  TempFile f("mag.csv");
  write_columns(f.path, "frequency_hz,H_mag", {t.columns[0], t.columns[1]});
  auto from_file = identify_file(f.path, FileOptions{});
  ASSERT_TRUE(from_file) << from_file.error().to_string();
  from_file->source.clear();
  EXPECT_EQ(to_json(*id), to_json(*from_file));
  // frf_receptance.truth.json: f_n = 50 Hz, zeta = 0.02 (magnitude only: half power).
  EXPECT_NEAR(id->recommended.natural_frequency_hz, 50.0, 0.5);
  EXPECT_NEAR(id->recommended.damping_ratio, 0.02, 0.004);
}

TEST(ApiFrf, BadInputIsAnErrorWithTheIndex) {
  const std::vector<double> f = {1, 2, 3, 3, 5, 6, 7, 8, 9, 10};
  const std::vector<std::complex<double>> h(10, {1.0, -1.0});
  auto e = identify_frf_data(f, h);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, ErrorCode::kMalformedInput);
  EXPECT_NE(e.error().message.find("frequency_hz[3]"), std::string::npos) << e.error().message;

  const std::vector<double> f2 = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  e = identify_frf_data(f2, std::span(h).first(9));
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, ErrorCode::kInvalidArgument);
  std::vector<double> coh(10, 0.9);
  coh[4] = 2.0;
  e = identify_frf_data(f2, h, coh);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("coherence[4]"), std::string::npos) << e.error().message;
  std::vector<std::complex<double>> hn = h;
  hn[6] = {std::nan(""), 0.0};
  e = identify_frf_data(f2, hn);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("response.real[6]"), std::string::npos) << e.error().message;
}

TEST(ApiSweep, BothRoutesGiveTheFileResults) {
  const std::string path = samples("sweep_force_acc.csv");  // time_s,force_n,accel_ms2
  const Table t = load(path);
  ASSERT_EQ(t.columns.size(), 3u);
  for (const bool frf : {true, false}) {
    SweepDataOptions o;
    o.frequency_domain = frf;
    o.identify.model = FrfModel::kAccelerance;
    o.input_name = t.names[1];
    o.output_name = t.names[2];
    o.source = path;
    const auto id = identify_sweep_data(t.columns[0], t.columns[1], t.columns[2], o);
    ASSERT_TRUE(id) << id.error().to_string();
    EXPECT_EQ(id->kind, "sweep");
    FileOptions fo;
    fo.frf = frf;
    fo.identify.model = FrfModel::kAccelerance;
    auto from_file = identify_file(path, fo);
    ASSERT_TRUE(from_file) << from_file.error().to_string();
    // The file route also says what it took each named column for; bare arrays have no names.
    if (!frf) {
      EXPECT_EQ(from_file->columns.size(), 2u);
    }
    from_file->columns.clear();
    EXPECT_EQ(to_json(*id), to_json(*from_file)) << (frf ? "FRF route" : "time-domain route");
  }
}

TEST(ApiSweep, SampleRateVariant) {
  const Table t = load(samples("sweep_force_acc.csv"));
  const double fs = 1.0 / (t.columns[0][1] - t.columns[0][0]);
  SweepDataOptions o;
  o.frequency_domain = true;
  o.identify.model = FrfModel::kAccelerance;
  const auto id = identify_sweep_data(t.columns[1], t.columns[2], fs, o);
  ASSERT_TRUE(id) << id.error().to_string();
  EXPECT_EQ(id->channel, "input -> output");
  // sweep_force_acc.truth.json: f_n = 20 Hz, zeta = 0.04.
  EXPECT_NEAR(id->recommended.natural_frequency_hz, 20.0, 0.2);
  EXPECT_NEAR(id->recommended.damping_ratio, 0.04, 0.004);
  auto e =
      identify_sweep_data(t.columns[1], std::span<const double>(t.columns[2]).first(10), fs, o);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, ErrorCode::kInvalidArgument);
}

// Independent calls on 8 threads give the sequential results, bit for bit.
TEST(ApiThreads, ConcurrentCallsGiveTheSequentialResults) {
  const Table decay = load(samples("decay_heavy.csv"));
  const Table frf = load(samples("frf_accelerance_reim.csv"));
  const Table sweep = load(samples("sweep_force_acc.csv"));
  const auto h = complex_of(frf, 1, 2);
  std::vector<DecaySimulation> sims(3);
  for (std::size_t i = 0; i < sims.size(); ++i) {
    sims[i].natural_frequency_hz = 8.0 + 7.0 * i;
    sims[i].damping_ratio = 0.01 + 0.02 * i;
    sims[i].samples = 1500;
    sims[i].noise_std = 0.02;
    sims[i].seed = 11 + i;
  }
  std::vector<TimeRecord> simulated;
  for (const auto& s : sims) simulated.push_back(simulate_free_decay(s));

  FrfDataOptions fo;
  fo.identify.model = FrfModel::kAccelerance;
  SweepDataOptions so;
  so.frequency_domain = true;
  so.identify.model = FrfModel::kAccelerance;
  const auto job = [&](std::size_t k) -> std::string {
    switch (k % 6) {
      case 0:
        return json_of(identify_decay_data(decay.columns[0], decay.columns[1]));
      case 1:
        return json_of(identify_frf_data(frf.columns[0], h, frf.columns[3], fo));
      case 2:
        return json_of(
            identify_sweep_data(sweep.columns[0], sweep.columns[1], sweep.columns[2], so));
      default: {
        const TimeRecord& r = simulated[k % 6 - 3];
        return json_of(identify_decay_data(r.channels.back().values, r.sample_rate_hz));
      }
    }
  };
  constexpr std::size_t kJobs = 6;
  std::vector<std::string> sequential(kJobs);
  for (std::size_t k = 0; k < kJobs; ++k) {
    sequential[k] = job(k);
    ASSERT_EQ(sequential[k].rfind("error", 0), std::string::npos) << sequential[k];
  }
  constexpr std::size_t kThreads = 8, kPerThread = 3;
  std::vector<std::vector<std::string>> got(kThreads);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] {
      for (std::size_t j = 0; j < kPerThread; ++j) got[i].push_back(job(i + j * kThreads));
    });
  }
  for (auto& th : threads) th.join();
  for (std::size_t i = 0; i < kThreads; ++i) {
    for (std::size_t j = 0; j < kPerThread; ++j) {
      EXPECT_EQ(got[i][j], sequential[(i + j * kThreads) % kJobs])
          << "thread " << i << " job " << j;
    }
  }
}

}  // namespace
}  // namespace sdofid
