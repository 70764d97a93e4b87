// Which damping model a free decay follows: the envelope's shape and the backbone (issue 22
// item 4). Nonlinear decays get their own model, not fake extra modes.
#include "pipeline/damping_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "output/format.hpp"
#include "sdofid/estimators/backbone.hpp"
#include "sdofid/pipeline/qualify.hpp"

namespace sdofid::detail {
namespace {

void drop_nonlinear(Identification& id) {
  std::erase(id.suspicions, Suspicion::kNonlinear);
  id.status = id.suspicions.empty() ? Status::kOk : Status::kSuspect;
}

// The test statistics, on the log_decrement_regression estimate (the peaks' own).
void note(Identification& id, const char* name, double value) {
  for (Estimate& e : id.estimates)
    if (e.method == "log_decrement_regression") e.numbers.emplace_back(name, value);
}

// The envelope falls faster than exponential at the end (C > 0, as friction makes it) beyond
// chance (p < kEnvelopeP) but with too small a friction share to call it Coulomb: suspect, the viscous
// zeta describes no envelope the record has.
bool envelope_not_exponential(Identification& id, const EnvelopeFit& env, double friction_share) {
  if (!env.valid || !(env.p_value < kEnvelopeP) || !(env.coulomb_per_s > 0.0) ||
      !(friction_share >= kEnvelopeSuspectShare))
    return false;
  id.warnings.push_back("the peak envelope is not exponential (F = " + fmt("%.3g", env.f_ratio) +
                        ", p = " + fmt("%.2g", env.p_value) + " against B exp(-alpha t) - C): "
                        "dry friction or another nonlinearity; zeta is an average over amplitude");
  add_suspicion(id, Suspicion::kNonlinear);
  return true;
}

bool coulomb(Identification& id, const LogDecrementResult& ld) {
  const EnvelopeFit env = fit_envelope(ld.peak_time_s, ld.peak_value);
  note(id, "envelope_coulomb_f_ratio", env.f_ratio);
  note(id, "envelope_coulomb_p_value", env.p_value);
  const double span = ld.peak_time_s.back() - ld.peak_time_s.front();
  const double fall = ld.peak_value.front() - ld.peak_value.back();
  const double friction_share = env.coulomb_per_s * span / fall;
  note(id, "envelope_friction_share", friction_share);
  if (!env.valid || !(env.p_value < kEnvelopeP) || !(env.coulomb_per_s > 0.0) ||
      !(friction_share >= kCoulombShare))
    return envelope_not_exponential(id, env, friction_share);
  const double fd = ld.damped_frequency_hz;
  const double wd = kTwoPi * fd;
  const double z = std::clamp(env.alpha_per_s / wd, 0.0, 0.99);
  Estimate e;
  e.method = "coulomb_envelope";
  e.natural_frequency_hz = fd / std::sqrt(1.0 - z * z);
  e.natural_frequency_hz_std = ld.damped_frequency_hz_std;
  e.damping_ratio = z;
  e.damping_ratio_std = env.alpha_per_s_std / wd;
  e.damped_frequency_hz = fd;
  e.numbers = {{"friction_amplitude_per_cycle", env.coulomb_per_s / fd},
               {"friction_amplitude_per_cycle_std", env.coulomb_per_s_std / fd},
               {"viscous_decay_rate_per_s", env.alpha_per_s},
               {"envelope_f_ratio", env.f_ratio}};
  e.note = "peak envelope B exp(-alpha t) - C: dry friction C, viscous alpha = zeta w_n; "
           "zeta is the viscous part only";
  id.estimates.insert(id.estimates.begin(), e);
  id.recommended = e;
  id.damping_model = DampingModel::kCoulomb;
  id.warnings.push_back("the envelope falls linearly (dry friction, Coulomb damping): the "
                        "amplitude drops by " + fmt("%.3g", env.coulomb_per_s / fd) +
                        " a cycle besides a viscous zeta " + fmt("%.3g", z) +
                        "; f_n from the peak times");
  drop_nonlinear(id);
  return true;
}

void amplitude_dependent(Identification& id, const LogDecrementResult& ld) {
  BackboneFit bb = fit_backbone(ld.peak_time_s, ld.peak_value);
  note(id, "backbone_slope_sigmas", std::abs(bb.slope_hz) / bb.slope_hz_std);
  note(id, "backbone_frequency_change", bb.relative_change);
  if (!bb.valid || !(std::abs(bb.slope_hz) > kBackboneSigmas * bb.slope_hz_std) ||
      !(bb.relative_change > kBackboneMinChange))
    return;
  const double z = std::isfinite(bb.zeta0) && bb.zeta0 > 0 ? bb.zeta0 : id.recommended.damping_ratio;
  const double zs = std::isfinite(bb.zeta0) && bb.zeta0 > 0 ? bb.zeta0_std
                                                             : id.recommended.damping_ratio_std;
  Estimate e;
  e.method = "backbone";
  e.natural_frequency_hz = bb.frequency0_hz / std::sqrt(1.0 - std::min(z * z, 0.98));
  e.natural_frequency_hz_std = bb.frequency0_hz_std;
  e.damping_ratio = z;
  e.damping_ratio_std = zs;
  e.damped_frequency_hz = bb.frequency0_hz;
  e.numbers = {{"backbone_slope_hz_per_amplitude2", bb.slope_hz},
               {"backbone_slope_std", bb.slope_hz_std},
               {"frequency_change", bb.relative_change}};
  e.note = "f and zeta against amplitude (`backbone`), extrapolated to zero amplitude";
  id.estimates.insert(id.estimates.begin(), e);
  id.recommended = e;
  id.damping_model = DampingModel::kAmplitudeDependent;
  id.backbone = std::move(bb.points);
  id.warnings.push_back("the frequency changes with amplitude by " +
                        fmt("%.2g", 100.0 * bb.relative_change) +
                        " % over the record: f_n and zeta are the small-amplitude limit of the "
                        "backbone (`backbone`: f_d and zeta against amplitude)");
  drop_nonlinear(id);
}

}  // namespace

void classify_damping(Identification& id, const LogDecrementResult& ld) {
  if (ld.peak_time_s.size() < 6) return;
  if (!coulomb(id, ld)) amplitude_dependent(id, ld);
}

}  // namespace sdofid::detail
