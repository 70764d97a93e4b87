// identify_responses and identify_impact: records with several channels (issue 21, items 2, 3, 6).
#include "sdofid/pipeline/identify_multi.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "output/format.hpp"
#include "pipeline/agreement.hpp"
#include "pipeline/modes.hpp"
#include "sdofid/fit/joint_decay_fit.hpp"

namespace sdofid {
namespace {

std::string num(double v, int digits = 5) { return detail::significant(v, digits); }

// Modes of different channels within this relative frequency are the same mode.
constexpr double kSameModeRelative = 0.05;
// At most this many modes in the joint fit (the decay route fits at most three a channel).
constexpr std::size_t kMaxJointModes = 4;


std::size_t index_at_or_after(const std::vector<double>& t, double v) {
  return static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), v) - t.begin());
}

using detail::number_of;

// One channel identified on its own.
struct Own {
  std::size_t index = 0;
  Identification id;
};

// The joint modes' start: the best channel's modes, then every other channel's mode not within
// kSameModeRelative of one already there.
std::vector<ModeGuess> joint_start(const std::vector<Own>& own, std::size_t best) {
  std::vector<ModeGuess> g;
  const auto push = [&](const ModeEstimate& m) {
    if (g.size() >= kMaxJointModes || !(m.natural_frequency_hz > 0.0) || !(m.damping_ratio > 0.0)) return;
    for (const auto& e : g) {
      if (std::abs(e.natural_frequency_hz - m.natural_frequency_hz) <
          kSameModeRelative * m.natural_frequency_hz)
        return;
    }
    g.push_back({m.natural_frequency_hz, m.damping_ratio});
  };
  push(detail::mode_of(own[best].id.recommended));
  for (const auto& m : own[best].id.modes) push(m);
  for (const auto& o : own) {
    for (const auto& m : o.id.modes) push(m);
  }
  return g;
}

Estimate joint_estimate(const JointDecayFitResult& j, std::size_t channels) {
  Estimate e = detail::mode_fit_estimate(j.modes.front(), "joint_time_fit");
  e.numbers = {{"channels", static_cast<double>(channels)},
               {"modes", static_cast<double>(j.modes.size())},
               {"chi2_per_dof", j.chi2_per_dof},
               {"correlation_fn_zeta", j.correlation_fn_zeta}};
  e.note = "one f_n and zeta per mode shared by every channel; each channel its own amplitude, "
           "phase, offset and noise level";
  if (!j.converged) e.note += "; the fit did not converge: " + j.termination;
  return e;
}

ChannelResult channel_result(const RecordPlan& plan, const Own& o) {
  ChannelResult c;
  const ChannelClass& cc = plan.channels[o.index];
  c.channel = cc.name;
  c.role = ChannelRole::kResponse;
  c.quantity = std::string(to_string(cc.quantity));
  c.estimate = detail::mode_of(o.id.recommended);
  c.modes = o.id.modes;
  c.status = o.id.status;
  return c;
}

}  // namespace

std::vector<ColumnBelief> column_beliefs(const RecordPlan& plan) {
  std::vector<ColumnBelief> out;
  for (const auto& c : plan.channels) {
    // The basis of the role, or where the role is the default, of the quantity.
    const RoleSource basis = c.role_source != RoleSource::kDefault ? c.role_source : c.quantity_source;
    out.push_back({c.name, c.role, std::string(to_string(c.quantity)), std::string(to_string(basis))});
  }
  return out;
}

// k and c of an estimate, with their standard errors (PhysicalParameters, delta method).
static PhysicalParameters physical_of(double mass_kg, const Estimate& e) {
  return physical_parameters(mass_kg, e.natural_frequency_hz, e.damping_ratio,
                             e.natural_frequency_hz_std, e.damping_ratio_std);
}

Expected<Identification> identify_responses(const TimeRecord& rec, const RecordPlan& plan,
                                            const IdentifyOptions& opt) {
  std::vector<Own> own;
  std::vector<std::string> warnings;
  std::optional<Error> first_error;
  for (std::size_t idx : plan.responses) {
    auto id = identify_free_decay(rec, idx, opt);
    if (!id) {
      if (!first_error) first_error = id.error();
      warnings.push_back("channel " + rec.channels[idx].name + " not identified: " + id.error().message);
      continue;
    }
    own.push_back({idx, std::move(*id)});
  }
  if (own.empty()) {
    return std::unexpected(first_error.value_or(
        Error{ErrorCode::kNotIdentifiable, "no response channel to identify", rec.source}));
  }
  std::size_t best = 0;
  for (std::size_t k = 1; k < own.size(); ++k) {
    if (detail::relative_error(own[k].id.recommended) < detail::relative_error(own[best].id.recommended)) best = k;
  }
  Identification id = own[best].id;  // curves, window, fit quality of the best channel
  for (const auto& o : own) id.channels.push_back(channel_result(plan, o));
  for (const auto& o : own) {
    for (const auto& w : o.id.warnings) warnings.push_back(rec.channels[o.index].name + ": " + w);
  }
  std::string names;
  for (const auto& o : own) names += (names.empty() ? "" : ", ") + rec.channels[o.index].name;
  id.channel = names;
  if (own.size() < 2) {
    id.warnings = std::move(warnings);
    return id;
  }

  // The joint fit over each channel's own window, of the channels whose own estimate is
  // determined (finite standard errors, a converged fit): a channel that bounds nothing must not
  // lend the joint estimate a precision it does not have.
  std::vector<const Own*> usable;
  for (const auto& o : own) {
    const Estimate& e = o.id.recommended;
    if (e.valid && o.id.fit.converged && std::isfinite(e.natural_frequency_hz_std) &&
        std::isfinite(e.damping_ratio_std)) {
      usable.push_back(&o);
    } else {
      warnings.push_back("channel " + rec.channels[o.index].name +
                         " is left out of the joint fit: its own estimate is not determined");
    }
  }
  if (usable.size() < 2) {
    id.warnings = std::move(warnings);
    return id;
  }
  std::vector<JointDecayChannel> jc;
  for (const Own* op : usable) {
    const Own& o = *op;
    const std::size_t lo = index_at_or_after(rec.time_s, o.id.window_start_s);
    const std::size_t hi = std::min(rec.size(), index_at_or_after(rec.time_s, o.id.window_end_s) + 1);
    const auto& x = rec.channels[o.index].values;
    JointDecayChannel c;
    c.time_s = std::span<const double>(rec.time_s).subspan(lo, hi - lo);
    c.x = std::span<const double>(x).subspan(lo, hi - lo);
    c.noise_std = o.id.fit.residual_rms > 0.0 ? o.id.fit.residual_rms : 1.0;
    const double drift = number_of(o.id.recommended, "drift_per_s");
    c.fit_drift = std::isfinite(drift) && drift != 0.0;
    jc.push_back(c);
  }
  JointDecayFitOptions jo;
  std::vector<Own> joint_own;
  std::size_t joint_best = 0;
  for (const Own* op : usable) {
    if (op == &own[best]) joint_best = joint_own.size();
    joint_own.push_back(*op);
  }
  jo.modes = joint_start(joint_own, joint_best);
  jo.max_iterations = opt.max_iterations;
  auto joint = fit_joint_decay(jc, jo);
  if (!joint || !joint->covariance_ok) {
    warnings.push_back("the joint fit of the channels failed (" +
                       (joint ? "no covariance: " + joint->termination : joint.error().message) +
                       "); the best channel's own estimate is reported");
    id.warnings = std::move(warnings);
    return id;
  }
  const Estimate je = joint_estimate(*joint, usable.size());
  id.estimates.insert(id.estimates.begin(), je);
  id.recommended = je;
  id.kind = "free_decay";
  id.modes.clear();
  for (const auto& m : joint->modes) {
    ModeEstimate e;
    e.natural_frequency_hz = m.natural_frequency_hz;
    e.natural_frequency_hz_std = m.natural_frequency_hz_std;
    e.damping_ratio = m.damping_ratio;
    e.damping_ratio_std = m.damping_ratio_std;
    id.modes.push_back(std::move(e));
  }
  // Each mode's amplitude in every channel of `channels` (NaN in one left out of the joint fit).
  for (const auto& o : own) {
    const auto it = std::find(usable.begin(), usable.end(), &o);
    const auto c = static_cast<std::size_t>(it - usable.begin());
    for (std::size_t m = 0; m < id.modes.size(); ++m) {
      id.modes[m].amplitude.push_back(it == usable.end() ? kNaN : joint->channels[c].amplitude[m]);
    }
  }
  detail::sort_by_frequency(id.modes);
  id.fit.converged = joint->converged;
  id.fit.termination = joint->termination;
  id.fit.iterations = joint->iterations;
  id.fit.residuals = joint->residuals;
  id.fit.parameters = joint->parameters;
  for (auto& w : detail::disagreements(id.channels)) warnings.push_back(std::move(w));
  if (opt.mass_kg) {
    id.physical = physical_of(*opt.mass_kg, je);
  }
  id.warnings = std::move(warnings);
  id.report = "joint free decay of " + names + ": f_n = " + num(je.natural_frequency_hz, 6) +
              " Hz, zeta = " + num(je.damping_ratio, 5) + " (" + std::to_string(usable.size()) +
              " channels, " + std::to_string(id.modes.size()) + " mode(s))";
  return id;
}

}  // namespace sdofid
