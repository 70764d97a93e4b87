// The C API (sdofid.h): the numbers of the C++ API, error codes equal to the CLI exit codes,
// the thread-local message and JSON, caller buffers, and no exception or crash on bad calls.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.hpp"
#include "sdofid.h"
#include "nlohmann/json.hpp"
#include "sdofid/pipeline/api.hpp"
#include "sdofid/io/csv.hpp"
#include "sdofid/core/error.hpp"
#include "sdofid/output/report.hpp"

namespace sdofid {
namespace {

using test::run_cli;
using test::samples;

static_assert(SDOFID_OK == static_cast<int>(ExitCode::kOk));
static_assert(SDOFID_ERROR_INTERNAL == static_cast<int>(ExitCode::kInternal));
static_assert(SDOFID_ERROR_INVALID_ARGUMENT == static_cast<int>(ExitCode::kUsage));
static_assert(SDOFID_ERROR_IO == static_cast<int>(ExitCode::kIo));
static_assert(SDOFID_ERROR_MALFORMED_INPUT == static_cast<int>(ExitCode::kMalformedInput));
static_assert(SDOFID_ERROR_NOT_IDENTIFIABLE == static_cast<int>(ExitCode::kNotIdentifiable));

Table load(const std::string& path) {
  auto t = read_csv(path);
  EXPECT_TRUE(t.has_value()) << (t ? "" : t.error().to_string());
  return t ? *t : Table{};
}

// Bitwise-equal doubles (NaN equal to NaN).
void expect_same(double a, double b, const char* what) {
  if (std::isnan(a) && std::isnan(b)) return;
  EXPECT_EQ(a, b) << what;
}

void expect_matches(const sdofid_result& r, const Identification& id) {
  expect_same(r.natural_frequency_hz, id.recommended.natural_frequency_hz, "f_n");
  expect_same(r.natural_frequency_hz_std, id.recommended.natural_frequency_hz_std, "f_n std");
  expect_same(r.damping_ratio, id.recommended.damping_ratio, "zeta");
  expect_same(r.damping_ratio_std, id.recommended.damping_ratio_std, "zeta std");
  expect_same(r.damped_frequency_hz, id.recommended.damped_frequency_hz, "f_d");
  expect_same(r.r_squared, id.fit.r_squared, "R^2");
  expect_same(r.window_start_s, id.window_start_s, "window start");
  expect_same(r.window_end_s, id.window_end_s, "window end");
  expect_same(r.sample_rate_hz, id.sample_rate_hz, "fs");
  EXPECT_EQ(r.converged, id.fit.converged ? 1.0 : 0.0);
  EXPECT_EQ(r.iterations, id.fit.iterations);
  EXPECT_EQ(r.samples, static_cast<double>(id.samples));
  EXPECT_EQ(r.samples_used, static_cast<double>(id.samples_used));
  EXPECT_EQ(r.estimates, static_cast<double>(id.estimates.size()));
  EXPECT_EQ(r.warnings, static_cast<double>(id.warnings.size()));
  EXPECT_STREQ(sdofid_method_name(static_cast<int>(r.method)), id.recommended.method.c_str());
  EXPECT_EQ(std::string(sdofid_last_json()), to_json(id, -1));
  EXPECT_STREQ(sdofid_last_error(), "");
}

bool all_nan(const sdofid_result& r) {
  return std::isnan(r.natural_frequency_hz) && std::isnan(r.damping_ratio) &&
         std::isnan(r.r_squared) && r.kind == 0.0 && r.converged == 0.0;
}

TEST(CApi, Version) {
  EXPECT_STREQ(sdofid_version(), "0.1.0");
  EXPECT_EQ(sdofid_abi_version(), SDOFID_ABI_VERSION);
  sdofid_options o;
  std::memset(&o, 0xff, sizeof o);
  sdofid_default_options(&o);
  EXPECT_EQ(o.max_iterations, 100);
  EXPECT_EQ(o.band_low_hz, 0.0);
  EXPECT_EQ(o.model, SDOFID_MODEL_RECEPTANCE);
  EXPECT_STREQ(sdofid_method_name(SDOFID_METHOD_TIME_FIT), "time_fit");
  EXPECT_STREQ(sdofid_method_name(12345), "other");
}

TEST(CApi, DecayFromSamplesIsTheCppResult) {
  const Table t = load(samples("decay_light.csv"));
  const std::vector<double>& time = t.columns[0];
  const std::vector<double>& x = t.columns[1];
  const double fs = 500.0;  // decay_light.truth.json

  sdofid_result r;
  ASSERT_EQ(sdofid_identify_decay(x.data(), x.size(), fs, nullptr, &r), SDOFID_OK)
      << sdofid_last_error();
  const auto id = identify_decay_data(x, fs);
  ASSERT_TRUE(id);
  expect_matches(r, *id);
  EXPECT_EQ(r.kind, SDOFID_KIND_FREE_DECAY);
  EXPECT_EQ(r.method, SDOFID_METHOD_TIME_FIT);
  EXPECT_NEAR(r.natural_frequency_hz, 12.5, 0.01);
  EXPECT_NEAR(r.damping_ratio, 0.01, 0.001);
  EXPECT_TRUE(std::isnan(r.stiffness_n_per_m));  // no mass given

  // A zero-initialised struct and sdofid_default_options are the defaults (NULL).
  sdofid_options zero = {};
  sdofid_result r0;
  ASSERT_EQ(sdofid_identify_decay(x.data(), x.size(), fs, &zero, &r0), SDOFID_OK);
  EXPECT_EQ(r0.natural_frequency_hz, r.natural_frequency_hz);
  EXPECT_EQ(r0.damping_ratio, r.damping_ratio);

  // With time stamps: the C++ time-stamp variant; with a mass: k = m w_n^2.
  sdofid_options o;
  sdofid_default_options(&o);
  o.mass_kg = 1.5;
  ASSERT_EQ(sdofid_identify_decay_with_time(time.data(), x.data(), x.size(), &o, &r), SDOFID_OK)
      << sdofid_last_error();
  DecayDataOptions co;
  co.identify.mass_kg = 1.5;
  const auto idt = identify_decay_data(time, x, co);
  ASSERT_TRUE(idt);
  expect_matches(r, *idt);
  const double wn = kTwoPi * r.natural_frequency_hz;
  EXPECT_NEAR(r.stiffness_n_per_m, 1.5 * wn * wn, 1e-9 * wn * wn);
  EXPECT_NEAR(r.damping_n_s_per_m, 2.0 * r.damping_ratio * std::sqrt(r.stiffness_n_per_m * 1.5),
              1e-9 * r.damping_n_s_per_m);
}

TEST(CApi, FrfComplexAndMagnitudeOnly) {
  const Table t = load(samples("frf_accelerance_reim.csv"));  // frequency_hz,H_re,H_im,coherence
  sdofid_options o = {};
  o.model = SDOFID_MODEL_ACCELERANCE;
  sdofid_result r;
  ASSERT_EQ(sdofid_identify_frf(t.columns[0].data(), t.columns[1].data(), t.columns[2].data(),
                                t.columns[3].data(), t.rows(), &o, &r),
            SDOFID_OK)
      << sdofid_last_error();
  std::vector<std::complex<double>> h(t.rows());
  for (std::size_t k = 0; k < h.size(); ++k) h[k] = {t.columns[1][k], t.columns[2][k]};
  FrfDataOptions co;
  co.identify.model = FrfModel::kAccelerance;
  const auto id = identify_frf_data(t.columns[0], h, t.columns[3], co);
  ASSERT_TRUE(id);
  expect_matches(r, *id);
  EXPECT_EQ(r.kind, SDOFID_KIND_FRF);
  EXPECT_NEAR(r.natural_frequency_hz, 80.0, 0.8);  // frf_accelerance_reim.truth.json
  EXPECT_NEAR(r.damping_ratio, 0.05, 0.005);

  // imag NULL: `real` is |H|.
  const Table m = load(samples("frf_receptance.csv"));  // frequency_hz,magnitude,phase_deg
  ASSERT_EQ(sdofid_identify_frf(m.columns[0].data(), m.columns[1].data(), nullptr, nullptr,
                                m.rows(), nullptr, &r),
            SDOFID_OK)
      << sdofid_last_error();
  FrfDataOptions receptance;  // NULL options: receptance as given, as a zero struct
  receptance.identify.model = FrfModel::kReceptance;
  const auto idm = identify_frf_magnitude_data(m.columns[0], m.columns[1], {}, receptance);
  ASSERT_TRUE(idm);
  expect_matches(r, *idm);
  EXPECT_NEAR(r.natural_frequency_hz, 50.0, 0.5);

  // SDOFID_MODEL_AUTO: the shape of least BIC, as the C++ default; the JSON says which and why.
  sdofid_options autom = {};
  autom.model = SDOFID_MODEL_AUTO;
  ASSERT_EQ(sdofid_identify_frf(t.columns[0].data(), t.columns[1].data(), t.columns[2].data(),
                                t.columns[3].data(), t.rows(), &autom, &r),
            SDOFID_OK)
      << sdofid_last_error();
  const auto ida = identify_frf_data(t.columns[0], h, t.columns[3]);
  ASSERT_TRUE(ida);
  expect_matches(r, *ida);
  EXPECT_EQ(ida->model_source, ModelSource::kCriterion);
  const auto j = nlohmann::json::parse(sdofid_last_json());
  EXPECT_EQ(j["model_source"], "criterion");
  EXPECT_EQ(j["model"], ida->model);
  EXPECT_EQ(j["model_scores"].size(), ida->model_scores.size());
}

TEST(CApi, SweepBothVariants) {
  const Table t = load(samples("sweep_force_acc.csv"));  // time_s,force_n,accel_ms2
  sdofid_options o = {};
  o.model = SDOFID_MODEL_ACCELERANCE;
  o.frequency_domain = 1;
  sdofid_result r;
  ASSERT_EQ(sdofid_identify_sweep_with_time(t.columns[0].data(), t.columns[1].data(),
                                            t.columns[2].data(), t.rows(), &o, &r),
            SDOFID_OK)
      << sdofid_last_error();
  SweepDataOptions co;
  co.identify.model = FrfModel::kAccelerance;
  co.frequency_domain = true;
  const auto id = identify_sweep_data(t.columns[0], t.columns[1], t.columns[2], co);
  ASSERT_TRUE(id);
  expect_matches(r, *id);
  EXPECT_EQ(r.kind, SDOFID_KIND_SWEEP);

  ASSERT_EQ(
      sdofid_identify_sweep(t.columns[1].data(), t.columns[2].data(), t.rows(), 400.0, &o, &r),
      SDOFID_OK)
      << sdofid_last_error();
  const auto idf = identify_sweep_data(t.columns[1], t.columns[2], 400.0, co);
  ASSERT_TRUE(idf);
  expect_matches(r, *idf);
  EXPECT_NEAR(r.natural_frequency_hz, 20.0, 0.2);  // sweep_force_acc.truth.json
  EXPECT_NEAR(r.damping_ratio, 0.04, 0.004);
}

TEST(CApi, FileIsTheCli) {
  const std::string path = samples("decay_light.csv");
  sdofid_result r;
  ASSERT_EQ(sdofid_identify_file(path.c_str(), nullptr, nullptr, nullptr, nullptr, &r), SDOFID_OK)
      << sdofid_last_error();
  const auto cli = run_cli({"--json", path});
  ASSERT_EQ(cli.exit_code, 0);
  const auto cli_line = run_cli({"--json", path, path});  // several files: one line each
  ASSERT_EQ(cli_line.exit_code, 0);
  EXPECT_EQ(std::string(sdofid_last_json()) + "\n",
            cli_line.out.substr(0, cli_line.out.find('\n') + 1));

  // A column by name, a two-channel record.
  const std::string two = samples("decay_two_channel.csv");
  EXPECT_EQ(sdofid_identify_file(two.c_str(), "response", nullptr, nullptr, nullptr, &r), SDOFID_OK)
      << sdofid_last_error();
  EXPECT_NEAR(r.natural_frequency_hz, 40.0, 0.1);  // decay_two_channel.truth.json
}

TEST(CApi, ErrorsAreTheCliExitCodes) {
  sdofid_result r;
  const std::string missing = "/nonexistent/dir/record.csv";
  EXPECT_EQ(sdofid_identify_file(missing.c_str(), nullptr, nullptr, nullptr, nullptr, &r),
            SDOFID_ERROR_IO);
  EXPECT_TRUE(all_nan(r));
  EXPECT_NE(std::string(sdofid_last_error()).find(missing), std::string::npos)
      << sdofid_last_error();
  const auto cli = run_cli({"--json", missing});
  EXPECT_EQ(cli.exit_code, SDOFID_ERROR_IO);
  EXPECT_EQ(std::string(sdofid_last_json()) + "\n", cli.out);

  // Ambiguous column: the CLI's usage error, with its message.
  const std::string two = samples("decay_two_channel.csv");
  const auto cli2 = run_cli({two, "--column", "nosuch"});
  EXPECT_EQ(sdofid_identify_file(two.c_str(), "nosuch", nullptr, nullptr, nullptr, &r),
            cli2.exit_code);
  EXPECT_NE(cli2.err.find(sdofid_last_error()), std::string::npos)
      << cli2.err << " vs " << sdofid_last_error();

  std::vector<double> x(50);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::cos(0.3 * i) * std::exp(-0.01 * i);
  x[20] = NAN;
  EXPECT_EQ(sdofid_identify_decay(x.data(), x.size(), 100.0, nullptr, &r),
            SDOFID_ERROR_MALFORMED_INPUT);
  EXPECT_NE(std::string(sdofid_last_error()).find("samples[20]"), std::string::npos);
  EXPECT_NE(std::string(sdofid_last_json()).find("\"exit_code\":4"), std::string::npos)
      << sdofid_last_json();
  x[20] = 0.0;

  // Bad arguments and options: SDOFID_ERROR_INVALID_ARGUMENT, never a crash.
  EXPECT_EQ(sdofid_identify_decay(nullptr, 10, 100.0, nullptr, &r), SDOFID_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(sdofid_identify_decay(x.data(), x.size(), 100.0, nullptr, nullptr),
            SDOFID_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(sdofid_identify_decay(x.data(), x.size(), -1.0, nullptr, &r),
            SDOFID_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(sdofid_identify_file(nullptr, nullptr, nullptr, nullptr, nullptr, &r),
            SDOFID_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(sdofid_identify_frf(nullptr, nullptr, nullptr, nullptr, 5, nullptr, &r),
            SDOFID_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(sdofid_identify_sweep(x.data(), nullptr, x.size(), 100.0, nullptr, &r),
            SDOFID_ERROR_INVALID_ARGUMENT);
  sdofid_options o = {};
  o.band_low_hz = 20.0;
  o.band_high_hz = 10.0;
  EXPECT_EQ(sdofid_identify_decay(x.data(), x.size(), 100.0, &o, &r),
            SDOFID_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(sdofid_last_error()).find("band"), std::string::npos);
  o = {};
  o.model = 99;
  EXPECT_EQ(sdofid_identify_decay(x.data(), x.size(), 100.0, &o, &r),
            SDOFID_ERROR_INVALID_ARGUMENT);
  o = {};
  o.mass_kg = -1.0;
  EXPECT_EQ(sdofid_identify_decay(x.data(), x.size(), 100.0, &o, &r),
            SDOFID_ERROR_INVALID_ARGUMENT);
  o = {};
  o.drift = 2;
  EXPECT_EQ(sdofid_identify_decay(x.data(), x.size(), 100.0, &o, &r),
            SDOFID_ERROR_INVALID_ARGUMENT);
  EXPECT_TRUE(all_nan(r));

  // Pure noise: a valid record without an identifiable oscillator is not a crash either.
  std::vector<double> zeros(500, 0.0);
  const int rc = sdofid_identify_decay(zeros.data(), zeros.size(), 100.0, nullptr, &r);
  EXPECT_TRUE(rc == SDOFID_ERROR_NOT_IDENTIFIABLE || rc == SDOFID_ERROR_MALFORMED_INPUT) << rc;
  EXPECT_STRNE(sdofid_last_error(), "");
}

TEST(CApi, CallerBuffersTruncateLikeSnprintf) {
  sdofid_result r;
  ASSERT_NE(sdofid_identify_file("/nonexistent.csv", nullptr, nullptr, nullptr, nullptr, &r),
            SDOFID_OK);
  const std::string full = sdofid_last_error();
  ASSERT_GT(full.size(), 10u);
  char small[8];
  EXPECT_EQ(sdofid_copy_last_error(small, sizeof small), full.size());
  EXPECT_EQ(std::string(small), full.substr(0, 7));
  std::vector<char> big(full.size() + 1);
  EXPECT_EQ(sdofid_copy_last_error(big.data(), big.size()), full.size());
  EXPECT_EQ(std::string(big.data()), full);
  EXPECT_EQ(sdofid_copy_last_error(nullptr, 0), full.size());  // ask for the length
  const std::string json = sdofid_last_json();
  std::vector<char> jb(json.size() + 1);
  EXPECT_EQ(sdofid_copy_last_json(jb.data(), jb.size()), json.size());
  EXPECT_EQ(std::string(jb.data()), json);
}

// The message is per thread: a success on one thread does not clear another's error, and
// concurrent calls give the sequential numbers.
TEST(CApi, LastErrorIsThreadLocalAndCallsRunConcurrently) {
  sdofid_result r;
  ASSERT_EQ(sdofid_identify_file("/nonexistent.csv", nullptr, nullptr, nullptr, nullptr, &r),
            SDOFID_ERROR_IO);
  const std::string mine = sdofid_last_error();

  const Table t = load(samples("decay_heavy.csv"));
  sdofid_result ref;
  ASSERT_EQ(sdofid_identify_decay(t.columns[1].data(), t.rows(), 400.0, nullptr, &ref), SDOFID_OK);
  const std::string ref_json = sdofid_last_json();
  ASSERT_EQ(sdofid_identify_file("/nonexistent.csv", nullptr, nullptr, nullptr, nullptr, &r),
            SDOFID_ERROR_IO);

  std::vector<std::string> json(6), err(6);
  std::vector<sdofid_result> res(6);
  std::vector<int> rc(6);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < res.size(); ++i) {
    threads.emplace_back([&, i] {
      rc[i] = sdofid_identify_decay(t.columns[1].data(), t.rows(), 400.0, nullptr, &res[i]);
      json[i] = sdofid_last_json();
      err[i] = sdofid_last_error();
    });
  }
  for (auto& th : threads) th.join();
  for (std::size_t i = 0; i < res.size(); ++i) {
    EXPECT_EQ(rc[i], SDOFID_OK);
    EXPECT_EQ(res[i].natural_frequency_hz, ref.natural_frequency_hz);
    EXPECT_EQ(res[i].damping_ratio, ref.damping_ratio);
    EXPECT_EQ(json[i], ref_json);
    EXPECT_EQ(err[i], "");
  }
  EXPECT_EQ(std::string(sdofid_last_error()), mine);  // this thread's error is still there
}

}  // namespace
}  // namespace sdofid
