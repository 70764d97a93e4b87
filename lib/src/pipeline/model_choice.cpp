// identify_frf: which FRF shape to fit (THEORY.md section 4): the one asked for, the one the
// file states, or the candidate of least BIC.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "output/format.hpp"
#include "pipeline/check_options.hpp"
#include "pipeline/frf_stages.hpp"
#include "pipeline/frf_route.hpp"
#include "pipeline/modes.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/pipeline/qualify.hpp"

namespace sdofid {
namespace {

// The shapes an FRF of unknown kind is tried as: one per numerator of THEORY.md section 4's
// Table 1 that a complex gain does not absorb (base-relative, eccentric-mass and seismometer
// are accelerance's Omega^2 / D, accelerometer is receptance's 1 / D).
constexpr std::array<FrfModel, 4> kCandidates{FrfModel::kReceptance, FrfModel::kMobility,
                                              FrfModel::kAccelerance,
                                              FrfModel::kTransmissibility};

// BIC differences below 2 are "not worth more than a bare mention" (Kass and Raftery 1995,
// J. Am. Stat. Assoc. 90, 773, section 3.2): then the shape is said to be uncertain.
constexpr double kWeakEvidenceBic = 2.0;
// Two shapes' poles that differ by more than this many combined standard errors are not the
// same answer: with the shape uncertain the result is then suspect (3 std: the first rule's
// "many standard errors off" begins there; 2 flagged 1 in 20 agreeing pairs).
constexpr double kPoleDisagreementSigmas = 3.0;

std::string num(double v, int digits = 4) { return detail::significant(v, digits); }

// The numerator of a shape up to a complex gain: shapes in one class fit the same. Those of
// one numerator power (THEORY.md section 4) do, but for transmissibility's (1 + i 2 zeta Omega)
// and transmitted force's Omega^2 (1 + i 2 zeta Omega).
int shape_class(FrfModel m) {
  if (m == FrfModel::kTransmissibility) return 3;
  if (m == FrfModel::kTransmittedForce) return 4;
  return numerator_power(m);
}

// BIC = m ln(2 cost / m) + k ln m of the recommended fit (2 cost: the weighted residual sum of
// squares); NaN when the recommendation is not a usable fit.
double bic_of(const Identification& id) {
  const double m = static_cast<double>(id.fit.residuals);
  const double k = static_cast<double>(id.fit.parameters);
  if (id.recommended.method != "frf_fit" || !id.recommended.valid || !(m > k) ||
      !std::isfinite(id.fit.weighted_cost))
    return kNaN;
  return m * std::log(std::max(2.0 * id.fit.weighted_cost, 1e-300) / m) + k * std::log(m);
}

bool same_band(const Identification& a, const Identification& b) {
  return a.band && b.band && a.band->low_hz == b.band->low_hz &&
         a.band->high_hz == b.band->high_hz && a.fit.residuals == b.fit.residuals;
}

// "an accelerance", "a mobility".
std::string article(std::string_view word) {
  const bool vowel = !word.empty() && std::string_view("aeiou").find(word.front()) != std::string_view::npos;
  return (vowel ? "an " : "a ") + std::string(word);
}

Expected<Identification> with_model(const FrfRecord& frf, const IdentifyOptions& options,
                                    FrfModel model) {
  IdentifyOptions o = options;
  o.model = model;
  return detail::identify_frf_shape(frf, o);
}

// Each candidate shape fitted; the one of least BIC kept, with every score.
Expected<Identification> choose_by_criterion(const FrfRecord& frf, const IdentifyOptions& options) {
  // Whether there is a resonance at all is decided once, by the first candidate's tests (the
  // refusals of identify_frf): asking every shape would multiply their false-alarm rate.
  std::vector<Expected<Identification>> tried;
  std::vector<double> scores;
  for (FrfModel m : kCandidates) {
    tried.push_back(with_model(frf, options, m));
    if (!tried.front()) return std::move(tried.front());
    scores.push_back(tried.back() ? bic_of(*tried.back()) : kNaN);
  }
  // The reference: the first candidate with a usable fit; only fits of its band compete.
  std::size_t ref = tried.size();
  for (std::size_t i = 0; i < tried.size() && ref == tried.size(); ++i)
    if (std::isfinite(scores[i])) ref = i;
  if (ref == tried.size()) {
    // No shape gives a usable fit: receptance's answer (its refusal or its warnings).
    if (tried.front()) tried.front()->model_source = ModelSource::kCriterion;
    return std::move(tried.front());
  }
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < tried.size(); ++i)
    if (std::isfinite(scores[i]) && same_band(*tried[i], *tried[ref])) order.push_back(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return scores[a] < scores[b]; });
  // Weak evidence is no evidence: within kWeakEvidenceBic of the best, the conventional
  // receptance (the first candidate, the shape assumed before any was stated) is kept.
  if (order.size() > 1 && order.front() != 0 && scores[0] - scores[order.front()] < kWeakEvidenceBic &&
      std::find(order.begin(), order.end(), std::size_t{0}) != order.end()) {
    order.erase(std::find(order.begin(), order.end(), std::size_t{0}));
    order.insert(order.begin(), 0);
  }
  Identification id = std::move(*tried[order.front()]);
  id.model_source = ModelSource::kCriterion;
  for (std::size_t i : order) id.model_scores.push_back({kCandidates[i], scores[i]});
  std::string text = "shape chosen by BIC: " + id.model;
  if (order.size() > 1) {
    const Identification& second = *tried[order[1]];
    const double delta = scores[order[1]] - scores[order.front()];
    char signed_delta[32];
    std::snprintf(signed_delta, sizeof signed_delta, "%+.3g", delta);
    text += " (runner-up " + second.model + ", BIC " + signed_delta + ")";
    // Two shapes that fit alike matter only when their poles differ: then a warning and a
    // suspicion; when they agree, f_n and zeta do not depend on the choice and it is a note in
    // the report (the model line shows the runner-up and its BIC), not a warning (it fired on
    // 26 % of clean receptance FRFs of small zeta: bench/false_alarms.cpp, RESULTS.md).
    if (std::abs(delta) < kWeakEvidenceBic) {
      const Estimate& b = second.recommended;
      const double apart = detail::sigmas_apart(id.recommended, b);
      const std::string alike = id.model + " and " + second.model + " fit it alike (BIC " +
                                num(std::abs(delta), 3) + " apart)";
      if (apart > kPoleDisagreementSigmas) {
        add_suspicion(id, Suspicion::kModelAmbiguous);
        id.warnings.push_back("the FRF's shape is uncertain: " + alike + ", and their poles differ (" +
                              second.model + ": f_n = " + num(b.natural_frequency_hz, 7) +
                              " Hz, zeta = " + num(b.damping_ratio, 4) + ", " + num(apart, 3) +
                              " std apart); name the FRF's quantity or give the model");
      } else {
        text += "; " + alike + ", their poles agree within " + num(kPoleDisagreementSigmas, 2) + " std";
      }
    }
  }
  id.report += "; " + text;
  return id;
}

}  // namespace

namespace {

Expected<Identification> identify_frf_resolved(const FrfRecord& frf,
                                               const IdentifyOptions& options) {
  if (options.model) {
    auto id = detail::identify_frf_shape(frf, options);
    if (!id) return id;
    id->model_source = ModelSource::kOption;
    if (frf.stated_model && shape_class(*frf.stated_model) != shape_class(*options.model))
      id->warnings.push_back("the file states " + article(to_string(*frf.stated_model)) +
                             " FRF (" + frf.stated_evidence + "); it was fitted as " +
                             std::string(to_string(*options.model)) + ", as asked");
    return id;
  }
  if (frf.stated_model) {
    auto id = with_model(frf, options, *frf.stated_model);
    if (!id) return id;
    id->model_source = frf.stated_by;
    id->model_evidence = frf.stated_evidence;
    id->report += "; shape from the file: " + frf.stated_evidence;
    return id;
  }
  return choose_by_criterion(frf, options);
}

// Other resonances are fitted in their own bands, at most this many: a table of 1001 lines
// over a free-free beam shows 6 (../shared/real_records/README.md, B4), and each costs a fit.
constexpr std::size_t kMaxOtherModes = 12;

// The identified mode with its residue magnitude in the FRF's units.
ModeEstimate fitted_mode(const Estimate& e) {
  ModeEstimate m = detail::mode_of(e);
  const double g = std::hypot(detail::number_of(e, "gain_re"), detail::number_of(e, "gain_im"));
  if (std::isfinite(g)) m.amplitude = {g};
  return m;
}

bool listed(const std::vector<ModeEstimate>& modes, double fn) {
  return std::any_of(modes.begin(), modes.end(), [&](const ModeEstimate& m) {
    return detail::same_mode_frequency(m.natural_frequency_hz, fn);
  });
}

// `modes` (issue 21, item 6): the identified mode, and, when no band was given, every other
// resonance of the table fitted in its own band with the shape chosen for the top level; one
// counts when its fit passes the resonance test with status ok and its pole lies in its band.
void list_modes(const FrfRecord& frf, const IdentifyOptions& options, Identification& id) {
  id.modes = {fitted_mode(id.recommended)};
  if (options.band || !id.band) return;
  IdentifyOptions in_band = options;
  in_band.model = parse_frf_model(id.model);
  for (const Band& b : detail::other_peak_bands(frf, options, *id.band, kMaxOtherModes)) {
    in_band.band = b;
    auto other = identify_frf_resolved(frf, in_band);
    if (!other || !other->recommended.valid) continue;
    qualify(*other);
    const double fn = other->recommended.natural_frequency_hz;
    if (other->status != Status::kOk || !(fn >= b.low_hz && fn <= b.high_hz) || listed(id.modes, fn))
      continue;
    id.modes.push_back(fitted_mode(other->recommended));
  }
  detail::sort_by_frequency(id.modes);
}

}  // namespace

Expected<Identification> identify_frf(const FrfRecord& frf, const IdentifyOptions& options) {
  if (auto ok = detail::check_options(options, frf); !ok) return std::unexpected(ok.error());
  auto id = identify_frf_resolved(frf, options);
  if (!id) return id;
  list_modes(frf, options, *id);
  qualify(*id);  // the status rules (pipeline/qualify.cpp)
  return id;
}

}  // namespace sdofid
