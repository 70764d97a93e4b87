// End-to-end tests of the sdof-id command line: output contract, exit codes, real records.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "pipeline/multi_frf_sim.hpp"

namespace sdofid::test {
namespace {

using nlohmann::json;

json parse_one(const CliRun& r) {
  json j = json::parse(r.out, nullptr, /*allow_exceptions=*/false);
  EXPECT_FALSE(j.is_discarded()) << "stdout is not one JSON object: " << r.out;
  return j;
}

TEST(Cli, JsonContractOnAFreeDecay) {
  const CliRun r = run_cli({shared("cases/decay_03.csv"), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_one(r);
  for (const char* key : {"natural_frequency_hz", "natural_frequency_hz_std", "damping_ratio",
                          "damping_ratio_std", "damped_frequency_hz", "method", "kind", "estimates",
                          "fit", "window_s", "sample_rate_hz", "samples", "warnings"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["kind"], "free_decay");
  EXPECT_EQ(j["method"], "time_fit");
  // Truth from cases/manifest.json: f_n 47.8704 Hz, zeta 0.03645 at 49 dB.
  EXPECT_NEAR(j["natural_frequency_hz"].get<double>(), 47.8704, 0.005 * 47.8704);
  EXPECT_NEAR(j["damping_ratio"].get<double>(), 0.03645, 0.03 * 0.03645);
  EXPECT_GT(j["natural_frequency_hz_std"].get<double>(), 0.0);
  ASSERT_GE(j["estimates"].size(), 3u);
  bool has_log_dec = false;
  for (const auto& e : j["estimates"]) has_log_dec |= e["method"] == "log_decrement_regression";
  EXPECT_TRUE(has_log_dec);
  EXPECT_TRUE(j["fit"]["converged"].get<bool>());
  EXPECT_GT(j["fit"]["r_squared"].get<double>(), 0.99);
  EXPECT_NEAR(j["sample_rate_hz"].get<double>(), 648.01, 0.01);
  EXPECT_EQ(j["samples"].get<int>(), 400);
}

TEST(Cli, ReadableReportHasTheTable) {
  const CliRun r = run_cli({shared("cases/decay_03.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("natural frequency"), std::string::npos);
  EXPECT_NE(r.out.find("+-"), std::string::npos);
  EXPECT_NE(r.out.find("log_decrement"), std::string::npos);
  EXPECT_NE(r.out.find("window:"), std::string::npos);
}

TEST(Cli, MassGivesStiffnessAndDamping) {
  const CliRun r = run_cli({shared("cases/decay_no_time_col.csv"), "--fs", "2048", "--mass", "12.5", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_one(r);
  const double fn = j["natural_frequency_hz"], zeta = j["damping_ratio"];
  const double wn = 2 * 3.14159265358979 * fn;
  EXPECT_NEAR(fn, 40.0, 0.2);
  EXPECT_NEAR(j["stiffness_n_per_m"].get<double>(), 12.5 * wn * wn, 1e-6 * 12.5 * wn * wn);
  EXPECT_NEAR(j["damping_n_s_per_m"].get<double>(), 2 * zeta * 12.5 * wn, 1e-6 * 2 * zeta * 12.5 * wn);
  // Their standard errors by the delta method from those of f_n and zeta.
  const double sf = j["natural_frequency_hz_std"], sz = j["damping_ratio_std"];
  const double k = j["stiffness_n_per_m"], c = j["damping_n_s_per_m"];
  EXPECT_NEAR(j["stiffness_n_per_m_std"].get<double>(), 2 * k * sf / fn, 1e-9 * k);
  EXPECT_NEAR(j["damping_n_s_per_m_std"].get<double>(),
              c * std::hypot(sf / fn, sz / zeta), 1e-6 * c * std::hypot(sf / fn, sz / zeta));
  const CliRun text = run_cli({shared("cases/decay_no_time_col.csv"), "--fs", "2048", "--mass", "12.5"});
  EXPECT_NE(text.out.find(" N/m  (mass 12.5 kg)"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("stiffness          k    = "), std::string::npos);
  EXPECT_NE(text.out.substr(text.out.find("stiffness")).find(" +- "), std::string::npos) << text.out;
}

// The global fit of several FRFs (identify_frfs) gives k and c with their standard errors too.
TEST(Cli, MassOnSeveralFrfsGivesTheStandardErrorsOfKAndC) {
  const CliRun r = run_cli({shared("field_cases/multi_frf_table_01.csv"), "--mass", "0.5", "--json"});
  const json j = parse_one(r);
  ASSERT_TRUE(j.contains("stiffness_n_per_m_std")) << r.out;
  const double fn = j["natural_frequency_hz"], sf = j["natural_frequency_hz_std"];
  const double k = j["stiffness_n_per_m"];
  ASSERT_TRUE(std::isfinite(sf) && sf > 0.0) << r.out;
  EXPECT_NEAR(j["stiffness_n_per_m_std"].get<double>(), 2 * k * sf / fn, 1e-9 * k);
  EXPECT_GT(j["damping_n_s_per_m_std"].get<double>(), 0.0);
}

// Real records (../shared/real_records/README.md).
TEST(Cli, RealImpactTestVtbCase1) {
  const CliRun r = run_cli({shared("real_records/free_decay/vtb_case1_impact_timeseries.csv"),
                            "--column", "ch2_response", "--band", "150:300", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_one(r);
  EXPECT_NEAR(j["natural_frequency_hz"].get<double>(), 212.10, 0.05);
  EXPECT_GE(j["damping_ratio"].get<double>(), 0.0007);
  EXPECT_LE(j["damping_ratio"].get<double>(), 0.0011);
  ASSERT_TRUE(j.contains("band_hz"));
  EXPECT_EQ(j["band_hz"][0].get<double>(), 150.0);
}

TEST(Cli, RealSeismometerDecaysWarnThatTheFrequencyDrifts) {
  for (const char* f : {"seismometer_blow.csv", "seismometer_blow5.csv"}) {
    const CliRun r = run_cli({shared(std::string("real_records/free_decay/") + f), "--json"});
    // The period shortens by about 10 % as the swing decays: f_n is an average over
    // amplitude, so the result is suspect (exit 6, reason "nonlinear"), its numbers printed.
    ASSERT_EQ(r.exit_code, 6) << f << ": " << r.err;
    const json j = parse_one(r);
    EXPECT_EQ(j["status"], "suspect") << f;
    bool nonlinear = false;
    for (const auto& s : j["suspect_reasons"]) nonlinear |= s == "nonlinear";
    EXPECT_TRUE(nonlinear) << f << ": " << j["suspect_reasons"].dump();
    EXPECT_GE(j["natural_frequency_hz"].get<double>(), 0.060) << f;
    EXPECT_LE(j["natural_frequency_hz"].get<double>(), 0.075) << f;
    EXPECT_GE(j["damping_ratio"].get<double>(), 0.05) << f;
    EXPECT_LE(j["damping_ratio"].get<double>(), 0.10) << f;
    bool drift = false;
    for (const auto& w : j["warnings"]) drift |= w.get<std::string>().find("drifts with amplitude") != std::string::npos;
    EXPECT_TRUE(drift) << f << ": " << j["warnings"].dump();
  }
}

struct Refusal {
  const char* file;
  int exit_code;
  const char* says;  // a piece of the message
  const char* where; // "file:line" prefix expected, or "" for file only
};

class CliRefuses : public ::testing::TestWithParam<Refusal> {};

TEST_P(CliRefuses, WithAClearOneLineErrorAndExitCode) {
  const Refusal& c = GetParam();
  const CliRun r = run_cli({shared(std::string("cases/") + c.file)});
  EXPECT_EQ(r.exit_code, c.exit_code) << r.err;
  EXPECT_NE(r.err.find(c.file), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(std::string(c.file) + c.where), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    BadInputs, CliRefuses,
    ::testing::Values(Refusal{"bad_empty.csv", 4, "empty", ":"},
                      Refusal{"bad_header_only.csv", 4, "no data", ":"},
                      Refusal{"bad_text.csv", 4, "abc", ":3:2:"},
                      Refusal{"bad_time_backwards.csv", 4, "increas", ":72:"},
                      Refusal{"bad_too_short.csv", 4, "too few rows", ":"},
                      Refusal{"bad_ragged.csv", 4, "field", ":3:"},
                      Refusal{"bad_no_fs.csv", 2, "--fs", ":"},
                      Refusal{"bad_binary.csv", 4, "binary", ":"},
                      Refusal{"bad_flat.csv", 5, "constant", ":"}));

TEST(Cli, ARecordWithAGapIsAnalysedOnItsLongestGapFreePartAndSaysSo) {
  // bad_nan.csv: one "nan" cell (row 52, t = 0.50 s) in 200 samples at 100 Hz of a 5.30516 Hz
  // sine (omega = 100/3 rad/s). The part after it (149 samples) is analysed: suspect, exit 6.
  const CliRun r = run_cli({shared("cases/bad_nan.csv")});
  EXPECT_EQ(r.exit_code, 6) << r.err;
  EXPECT_NE(r.out.find("warning: 1 missing sample(s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("149 of 200 samples"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("sdof-id: suspect: samples are missing"), std::string::npos) << r.err;
  const CliRun j = run_cli({shared("cases/bad_nan.csv"), "--json"});
  EXPECT_EQ(j.exit_code, 6);
  EXPECT_NE(j.out.find("\"status\": \"suspect\""), std::string::npos) << j.out;
  EXPECT_NE(j.out.find("\"missing_samples\""), std::string::npos) << j.out;
  EXPECT_NE(j.out.find("5.3051"), std::string::npos) << j.out;
}

TEST(Cli, MissingFileDirectoryAndUsageErrors) {
  CliRun r = run_cli({"/nonexistent/decay.csv"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("/nonexistent/decay.csv"), std::string::npos);
  // A directory without its trailing slash is the batch of its records, as with the slash
  // (issue 23 item 3): the same table and the same worst exit code.
  r = run_cli({shared("cases")});
  const CliRun slash = run_cli({shared("cases") + "/"});
  EXPECT_EQ(r.exit_code, slash.exit_code) << r.err;
  EXPECT_EQ(r.out, slash.out);
  EXPECT_NE(r.err.find("of 46 records failed"), std::string::npos) << r.err;
  r = run_cli({shared("cases/decay_00.csv"), "--band", "300:150"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--band"), std::string::npos);
  r = run_cli({shared("cases/decay_00.csv"), "--no-such-option"});
  EXPECT_EQ(r.exit_code, 2);
  r = run_cli({});
  EXPECT_EQ(r.exit_code, 2);
  r = run_cli({shared("cases/decay_00.csv"), "--model", "bogus"});
  EXPECT_EQ(r.exit_code, 2);
  r = run_cli({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--band"), std::string::npos);
}

TEST(Cli, SeveralColumnsAreEachIdentified) {
  // Three channels after time, nothing said and no --column: each is identified on its own
  // (`channels`); ramps bound no f_n or zeta, so no joint estimate lends them a precision.
  const auto dir = std::filesystem::temp_directory_path() / ("sdofid-amb-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = dir / "three.csv";
  {
    std::ofstream o(file);
    o << "time_s,a,b,c\n";
    for (int i = 0; i < 100; ++i) o << i * 0.01 << "," << i << "," << -i << "," << 2 * i << "\n";
  }
  const CliRun r = run_cli({"--json", file.string()});
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r.out << r.err;
  ASSERT_TRUE(j.contains("channels"));
  ASSERT_EQ(j["channels"].size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(j["channels"][k]["channel"], std::string(1, char('a' + k)));
  EXPECT_NE(j["method"], "joint_time_fit");
  EXPECT_TRUE(j["natural_frequency_hz_std"].is_null()) << j["natural_frequency_hz_std"];
  std::filesystem::remove_all(dir);
}

// A seeded table of three FRFs of one pole (residues 1, -0.5, 0.25), as a CSV and as a
// universal file with three dataset-58 blocks.
std::vector<FrfRecord> three_frfs() {
  sdofid::testing::MultiFrfTest t;
  const double fn = 75.0, zeta = 0.012, peak = 1.0 / (2.0 * zeta);
  t.channels = {{fn, zeta, 1.0, 0.01 * peak}, {fn, zeta, -0.5, 0.005 * peak}, {fn, zeta, 0.25, 0.003 * peak}};
  t.f_max_hz = 150.0;
  return sdofid::testing::multi_frf_records(t);
}

void expect_three_channels_and_a_global_fit(const json& j, const std::vector<std::string>& names) {
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["kind"], "frf");
  EXPECT_EQ(j["method"], "joint_frf_fit");
  EXPECT_EQ(j["status"], "ok");
  EXPECT_NEAR(j["natural_frequency_hz"].get<double>(), 75.0, 4.0 * j["natural_frequency_hz_std"].get<double>());
  EXPECT_NEAR(j["damping_ratio"].get<double>(), 0.012, 4.0 * j["damping_ratio_std"].get<double>());
  ASSERT_EQ(j["channels"].size(), names.size());
  for (std::size_t k = 0; k < names.size(); ++k) {
    const json& c = j["channels"][k];
    EXPECT_EQ(c["channel"], names[k]);
    EXPECT_EQ(c["role"], "response");
    for (const char* f : {"natural_frequency_hz", "natural_frequency_hz_std", "damping_ratio", "damping_ratio_std"})
      EXPECT_TRUE(c[f].is_number()) << f;
    EXPECT_GT(c["natural_frequency_hz_std"].get<double>(), j["natural_frequency_hz_std"].get<double>());
  }
  ASSERT_EQ(j["modes"].size(), 1u);
  ASSERT_EQ(j["modes"][0]["residue"].size(), names.size());
  EXPECT_LT(j["modes"][0]["residue"][1][0].get<double>(), 0.0);  // the sign-flipped residue
}

TEST(Cli, EveryFrfOfATableAndOfAUniversalFileWithAGlobalFit) {
  const auto dir = std::filesystem::temp_directory_path() / ("sdofid-frfs-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto frfs = three_frfs();
  sdofid::testing::write_multi_frf_csv(frfs, dir / "frfs.csv");
  ASSERT_TRUE(sdofid::testing::write_multi_frf_uff(frfs, dir / "frfs.uff"));
  const CliRun a = run_cli({"--json", (dir / "frfs.csv").string()});
  EXPECT_EQ(a.exit_code, 0) << a.err;
  expect_three_channels_and_a_global_fit(parse_one(a), {"H1", "H2", "H3"});
  const CliRun b = run_cli({"--json", (dir / "frfs.uff").string()});
  EXPECT_EQ(b.exit_code, 0) << b.err;
  expect_three_channels_and_a_global_fit(parse_one(b), {"2:+Z", "3:+Z", "4:+Z"});
  // --column and --block still pick one FRF.
  const json c = parse_one(run_cli({"--json", "--column", "H3", (dir / "frfs.csv").string()}));
  EXPECT_EQ(c["method"], "frf_fit");
  EXPECT_FALSE(c.contains("channels"));
  const json d = parse_one(run_cli({"--json", "--block", "2", (dir / "frfs.uff").string()}));
  EXPECT_EQ(d["method"], "frf_fit");
  EXPECT_FALSE(d.contains("channels"));
  // The text report lists the channels.
  const CliRun t = run_cli({(dir / "frfs.csv").string()});
  EXPECT_NE(t.out.find("joint_frf_fit"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("H3"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sdofid::test
