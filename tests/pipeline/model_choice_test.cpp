// Tests of identify_frf's choice of the FRF shape (THEORY.md section 4): as given, as the file
// states, or by least BIC among the candidate shapes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>

#include "sdofid/model/simulate.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid {
namespace {

using ::testing::HasSubstr;

// A heavily damped FRF (zeta 0.1: the shapes differ over the band) at 1 % noise of its peak.
FrfRecord noisy(FrfModel model, std::uint64_t seed) {
  FrfSimulation s;
  s.natural_frequency_hz = 50.0;
  s.damping_ratio = 0.1;
  s.model = model;
  s.gain = std::polar(3.0, 0.4);
  s.min_frequency_hz = 5.0;
  s.max_frequency_hz = 150.0;
  s.lines = 400;
  s.seed = seed;
  const FrfRecord clean = simulate_frf(s);
  double peak = 0.0;
  for (const auto& h : clean.response) peak = std::max(peak, std::abs(h));
  s.noise_std = 0.01 * peak;
  return simulate_frf(s);
}

bool has_warning(const Identification& id, const std::string& text) {
  for (const std::string& w : id.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

TEST(ModelChoice, CriterionPicksTheTrueShapeAndReportsEveryScore) {
  for (FrfModel truth : {FrfModel::kReceptance, FrfModel::kMobility, FrfModel::kAccelerance,
                         FrfModel::kTransmissibility}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const auto id = identify_frf(noisy(truth, seed));
      ASSERT_TRUE(id) << id.error().to_string();
      EXPECT_EQ(id->model, to_string(truth)) << "seed " << seed;
      EXPECT_EQ(id->model_source, ModelSource::kCriterion);
      ASSERT_EQ(id->model_scores.size(), 4u);
      EXPECT_EQ(id->model_scores.front().model, truth);
      EXPECT_LT(id->model_scores[0].bic, id->model_scores[1].bic);
      EXPECT_THAT(id->report, HasSubstr("shape chosen by BIC"));
      EXPECT_NEAR(id->recommended.natural_frequency_hz, 50.0, 0.25) << to_string(truth);
      EXPECT_NEAR(id->recommended.damping_ratio, 0.1, 0.01) << to_string(truth);
    }
  }
}

TEST(ModelChoice, TheFileStatedShapeIsUsedWithoutCriterion) {
  FrfRecord r = noisy(FrfModel::kAccelerance, 7);
  r.stated_model = FrfModel::kAccelerance;
  r.stated_by = ModelSource::kNames;
  r.stated_evidence = "unit '(m/s^2)/N'";
  const auto id = identify_frf(r);
  ASSERT_TRUE(id);
  EXPECT_EQ(id->model, "accelerance");
  EXPECT_EQ(id->model_source, ModelSource::kNames);
  EXPECT_EQ(id->model_evidence, "unit '(m/s^2)/N'");
  EXPECT_TRUE(id->model_scores.empty());
  EXPECT_NEAR(id->recommended.natural_frequency_hz, 50.0, 0.25);
}

TEST(ModelChoice, AnOptionAgainstTheFileIsAWarning) {
  FrfRecord r = noisy(FrfModel::kAccelerance, 8);
  r.stated_model = FrfModel::kAccelerance;
  r.stated_by = ModelSource::kHeader;
  r.stated_evidence = "UFF58 header: ordinate acceleration over excitation force";
  IdentifyOptions o;
  o.model = FrfModel::kReceptance;
  const auto against = identify_frf(r, o);
  ASSERT_TRUE(against);
  EXPECT_EQ(against->model, "receptance");
  EXPECT_EQ(against->model_source, ModelSource::kOption);
  EXPECT_TRUE(has_warning(*against, "the file states an accelerance FRF"));
  // The same shape under another name (seismometer: Omega^2 / D as accelerance): no warning.
  o.model = FrfModel::kSeismometer;
  const auto same = identify_frf(r, o);
  ASSERT_TRUE(same);
  EXPECT_FALSE(has_warning(*same, "the file states"));
}

}  // namespace
}  // namespace sdofid
