// Every committed sample record is identified by the CLI within 5 Cramer-Rao bounds of the
// truth in its sidecar (sweeps, which have no bound in the sidecar: within 1 % / 10 %).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"

namespace sdofid::test {
namespace {

using nlohmann::json;

TEST(SampleRecords, IdentifiedWithinTheirBounds) {
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(SDOFID_SAMPLES_DIR)) {
    const std::string path = entry.path().string();
    if (!path.ends_with(".truth.json")) continue;
    const json truth = json::parse(slurp(entry.path()));
    const std::string record = (entry.path().parent_path() / truth["file"].get<std::string>()).string();
    const std::string kind = truth["kind"];
    CliRun r;
    if (kind == "free_decay") {
      r = run_cli({record, "--json", "--column", truth["response_column"].get<std::string>()});
    } else {
      r = run_cli({record, "--json", "--frf", "--model", truth["model"].get<std::string>()});
    }
    ASSERT_EQ(r.exit_code, 0) << record << ": " << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j["kind"], kind) << record;
    const double fn = truth["natural_frequency_hz"], zeta = truth["damping_ratio"];
    double tol_f = 0.01, tol_z = 0.10;
    if (truth.contains("crlb")) {
      tol_f = 5.0 * truth["crlb"]["rel_fn"].get<double>();
      tol_z = 5.0 * truth["crlb"]["rel_zeta"].get<double>();
    }
    EXPECT_NEAR(j["natural_frequency_hz"].get<double>() / fn, 1.0, tol_f) << record;
    EXPECT_NEAR(j["damping_ratio"].get<double>() / zeta, 1.0, tol_z) << record;
    ++checked;
  }
  EXPECT_GE(checked, 7);
}

}  // namespace
}  // namespace sdofid::test
