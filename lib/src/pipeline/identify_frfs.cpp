// identify_frfs: every FRF of a table or universal file, and their global fit (issue 21, item 5).
#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include "output/format.hpp"
#include "pipeline/agreement.hpp"
#include "pipeline/modes.hpp"
#include "sdofid/fit/frf_fit.hpp"
#include "sdofid/fit/joint_frf_fit.hpp"
#include "sdofid/pipeline/identify_multi.hpp"
#include "sdofid/pipeline/qualify.hpp"

namespace sdofid {
namespace {

using Complex = std::complex<double>;

std::string num(double v, int digits = 6) { return detail::significant(v, digits); }

// BIC differences below 2 are no evidence (Kass and Raftery 1995, as model_choice.cpp): the
// conventional receptance is then kept for the FRFs of unstated shape, as for one FRF.
constexpr double kWeakEvidenceBic = 2.0;

using detail::number_of;

// One FRF identified on its own.
struct Own {
  std::size_t index = 0;
  Identification id;
};

// The response quantity an FRF shape measures ("" where the shape does not say).
std::string quantity_of(std::string_view model) {
  if (model == "receptance") return "displacement";
  if (model == "mobility") return "velocity";
  if (model == "accelerance") return "acceleration";
  return "";
}

ChannelResult channel_result(const Own& o) {
  ChannelResult c;
  c.channel = o.id.channel;
  c.role = ChannelRole::kResponse;
  const bool stated = o.id.model_source == ModelSource::kNames ||
                      o.id.model_source == ModelSource::kHeader ||
                      o.id.model_source == ModelSource::kOption;
  c.quantity = stated ? quantity_of(o.id.model) : "";
  c.estimate = detail::mode_of(o.id.recommended);
  c.modes = {c.estimate};
  c.status = o.id.status;
  c.model = o.id.model;
  c.model_source = o.id.model_source;
  return c;
}

// The FRFs whose shape nothing states take one shape: the candidate of least BIC summed over
// them (one test, one measured quantity), receptance within kWeakEvidenceBic of it. Those fitted
// otherwise on their own are refitted with it.
void common_shape(std::span<const FrfRecord> frfs, const IdentifyOptions& opt, std::vector<Own>& own,
                  std::vector<std::string>& warnings) {
  std::map<FrfModel, std::pair<double, std::size_t>> sum;
  std::size_t voters = 0;
  for (const Own& o : own) {
    if (o.id.model_source != ModelSource::kCriterion || o.id.model_scores.empty()) continue;
    ++voters;
    for (const ModelScore& s : o.id.model_scores) {
      if (!std::isfinite(s.bic)) continue;
      sum[s.model].first += s.bic;
      ++sum[s.model].second;
    }
  }
  if (voters < 2) return;
  std::optional<FrfModel> best;
  for (const auto& [m, v] : sum) {
    if (v.second == voters && (!best || v.first < sum[*best].first)) best = m;
  }
  if (!best) return;
  const auto rec = sum.find(FrfModel::kReceptance);
  if (rec != sum.end() && rec->second.second == voters && rec->second.first - sum[*best].first < kWeakEvidenceBic)
    best = FrfModel::kReceptance;
  const std::string name(to_string(*best));
  for (Own& o : own) {
    if (o.id.model_source != ModelSource::kCriterion || o.id.model == name) continue;
    IdentifyOptions one = opt;
    one.model = *best;
    auto again = identify_frf(frfs[o.index], one);
    if (!again) continue;
    std::vector<ModelScore> scores = std::move(o.id.model_scores);
    o.id = std::move(*again);
    o.id.model_source = ModelSource::kCriterion;
    o.id.model_scores = std::move(scores);
    std::erase_if(o.id.warnings, [](const std::string& w) { return w.starts_with("the file states"); });
  }
  warnings.push_back("the shape of the " + std::to_string(voters) +
                     " FRFs that do not state one was chosen jointly by BIC: " + name);
}

// The lines of a channel's band as its own fit saw them (its curves), and sigma_j: the
// coherence's relative noise (or 1) times the level that makes the own fit's weighted residual
// variance 1.
struct ChannelLines {
  std::vector<double> f;
  std::vector<Complex> h;
  std::vector<double> sigma;
};

ChannelLines channel_lines(const FrfRecord& frf, const Identification& id) {
  ChannelLines c;
  const Curves& cv = id.curves;
  const bool complex_data = frf.has_phase && cv.data_imag.size() == cv.x.size();
  std::vector<Complex> fit;
  for (std::size_t j = 0; j < cv.x.size(); ++j) {
    c.f.push_back(cv.x[j]);
    c.h.emplace_back(cv.data[j], complex_data ? cv.data_imag[j] : 0.0);
    fit.emplace_back(j < cv.fit.size() ? cv.fit[j] : 0.0,
                     complex_data && j < cv.fit_imag.size() ? cv.fit_imag[j] : 0.0);
  }
  std::vector<double> rel(c.f.size(), 1.0);
  if (!frf.coherence.empty() && !c.f.empty()) {
    const auto first = static_cast<std::size_t>(
        std::lower_bound(frf.frequency_hz.begin(), frf.frequency_hz.end(), c.f.front()) - frf.frequency_hz.begin());
    if (first + c.f.size() <= frf.size()) {
      rel = coherence_noise_std(std::span<const Complex>(frf.response).subspan(first, c.f.size()),
                                std::span<const double>(frf.coherence).subspan(first, c.f.size()));
    }
  }
  double ss = 0.0;
  for (std::size_t j = 0; j < c.f.size(); ++j) ss += std::norm(c.h[j] - fit[j]) / (rel[j] * rel[j]);
  const double dof = static_cast<double>(id.fit.residuals) - static_cast<double>(id.fit.parameters);
  const double level = dof > 0.0 && ss > 0.0 ? std::sqrt(ss / dof) : 1.0;
  for (double r : rel) c.sigma.push_back(r * level);
  return c;
}

bool usable(const Identification& id) {
  const Estimate& e = id.recommended;
  return e.method == "frf_fit" && e.valid && id.fit.converged && std::isfinite(e.natural_frequency_hz_std) &&
         std::isfinite(e.damping_ratio_std) && !id.curves.x.empty();
}

// The joint fit from each start (the channels' inverse-variance mean, then each one's own);
// the converged fit of least cost with a covariance.
std::optional<JointFrfFitResult> best_joint_fit(const std::vector<JointFrfChannel>& jc,
                                                const std::vector<const Own*>& use, int max_iterations) {
  std::vector<double> f, sf, z, sz;
  for (const Own* o : use) {
    f.push_back(o->id.recommended.natural_frequency_hz);
    sf.push_back(o->id.recommended.natural_frequency_hz_std);
    z.push_back(o->id.recommended.damping_ratio);
    sz.push_back(o->id.recommended.damping_ratio_std);
  }
  std::vector<ModeGuess> starts = {{detail::pool(f, sf).value, detail::pool(z, sz).value}};
  for (std::size_t k = 0; k < f.size(); ++k) starts.push_back({f[k], z[k]});
  std::optional<JointFrfFitResult> best;
  for (const ModeGuess& s : starts) {
    JointFrfFitOptions o;
    o.modes = {s};
    o.max_iterations = max_iterations;
    auto r = fit_joint_frf(jc, o);
    if (!r || !r->covariance_ok) continue;
    if (!best || (r->converged && !best->converged) ||
        (r->converged == best->converged && r->weighted_cost < best->weighted_cost))
      best = std::move(*r);
  }
  return best;
}

Estimate joint_estimate(const JointFrfFitResult& j, std::size_t channels) {
  Estimate e = detail::mode_fit_estimate(j.modes.front(), "joint_frf_fit");
  e.numbers = {{"channels", static_cast<double>(channels)},
               {"chi2_per_dof", j.chi2_per_dof},
               {"correlation_fn_zeta", j.correlation_fn_zeta},
               {"heteroscedastic", j.heteroscedastic ? 1.0 : 0.0}};
  e.note = "global fit: one f_n and zeta shared by every FRF, each FRF its own residue (and "
           "residual terms where its own fit has them), weighted by its own noise level";
  if (!j.converged) e.note += "; the fit did not converge: " + j.termination;
  return e;
}

// One mode of the FRFs: the channels' own identifications of it (each channel's dominant mode,
// or its fit in the band of the channel that shows the mode best), and the global fit.
struct ModeGroup {
  std::vector<const Own*> members;   // the channels' own identifications of the mode
  const Own* rep = nullptr;          // the best-determined of them
  std::optional<Estimate> joint;     // the global fit's estimate
  std::vector<Complex> residue;      // per FRF of the record (NaN: not in the global fit)
  FitQuality fit;
  bool suspect = false;              // the members disagree with one shared pole
  bool dominant_somewhere = true;    // some FRF's own dominant mode (not only a seeded one)
  std::vector<std::string> warnings;
};

// Do the channels' own poles agree with the shared one? chi^2 of their f_n and of their zeta
// about the joint values over channels - 1 degrees of freedom; beyond the 0.999 quantile the
// mode is suspect and the joint std is widened by sqrt(chi^2 / dof), as pooled hits' are.
void agreement(const std::vector<const Own*>& use, ModeGroup& g) {
  Estimate& e = *g.joint;
  double cf = 0.0, cz = 0.0;
  for (const Own* o : use) {
    const Estimate& c = o->id.recommended;
    cf += std::pow((c.natural_frequency_hz - e.natural_frequency_hz) / c.natural_frequency_hz_std, 2.0);
    cz += std::pow((c.damping_ratio - e.damping_ratio) / c.damping_ratio_std, 2.0);
  }
  const double dof = static_cast<double>(use.size()) - 1.0;
  const double limit = detail::chi2_quantile(dof, detail::kZ999);
  e.numbers.push_back({"chi2_channels_frequency", cf});
  e.numbers.push_back({"chi2_channels_damping", cz});
  if (!(cf > limit) && !(cz > limit)) return;
  e.natural_frequency_hz_std *= std::sqrt(std::max(1.0, cf / dof));
  e.damping_ratio_std *= std::sqrt(std::max(1.0, cz / dof));
  g.warnings.push_back("the FRFs' own poles near " + num(e.natural_frequency_hz, 5) +
                       " Hz disagree with one shared pole: chi^2 of f_n " + num(cf, 3) + ", of zeta " +
                       num(cz, 3) + " over " + num(dof, 2) + " degrees of freedom (0.999 quantile " +
                       num(limit, 3) + "); the joint standard errors are widened by sqrt(chi^2 / dof)");
  g.suspect = true;
}

// The global fit of the group's usable members.
void global_fit(std::span<const FrfRecord> frfs, const IdentifyOptions& opt, ModeGroup& g) {
  std::vector<const Own*> use;
  for (const Own* o : g.members) {
    if (usable(o->id)) {
      use.push_back(o);
    } else {
      g.warnings.push_back("FRF " + o->id.channel + " is left out of the global fit near " +
                           num(g.rep->id.recommended.natural_frequency_hz, 5) +
                           " Hz: its own estimate is not determined");
    }
  }
  g.residue.assign(frfs.size(), Complex(kNaN, kNaN));
  if (use.size() < 2) return;
  std::vector<ChannelLines> lines;
  for (const Own* o : use) lines.push_back(channel_lines(frfs[o->index], o->id));
  std::vector<JointFrfChannel> jc;
  for (std::size_t k = 0; k < use.size(); ++k) {
    const Identification& c = use[k]->id;
    JointFrfChannel ch;
    ch.frequency_hz = lines[k].f;
    ch.response = lines[k].h;
    ch.noise_std = lines[k].sigma;
    ch.model = parse_frf_model(c.model).value_or(FrfModel::kReceptance);
    ch.magnitude_only = !frfs[use[k]->index].has_phase;
    ch.conjugate = number_of(c.recommended, "conjugated") == 1.0;
    ch.real_gain = number_of(c.recommended, "real_gain") == 1.0;
    ch.residual_terms = number_of(c.recommended, "residual_terms") == 1.0;
    jc.push_back(std::move(ch));
  }
  const auto joint = best_joint_fit(jc, use, opt.max_iterations);
  if (!joint) {
    g.warnings.push_back("the global fit of the FRFs near " + num(g.rep->id.recommended.natural_frequency_hz, 5) +
                         " Hz failed; the best FRF's own estimate is reported");
    return;
  }
  g.joint = joint_estimate(*joint, use.size());
  g.fit.converged = joint->converged;
  g.fit.termination = joint->termination;
  g.fit.iterations = joint->iterations;
  g.fit.residuals = joint->residuals;
  g.fit.parameters = joint->parameters;
  g.fit.weighted_cost = joint->weighted_cost;
  for (std::size_t k = 0; k < use.size(); ++k) g.residue[use[k]->index] = joint->channels[k].gain.front();
  agreement(use, g);
}

bool same_mode(const Identification& a, const Identification& b) {
  return detail::same_mode_frequency(a.recommended.natural_frequency_hz, b.recommended.natural_frequency_hz);
}

// The band a mode of an FRF's `modes` is identified in again: +- 4 half-power widths (the
// automatic band's, identify_frf.cpp), at least +- 15 lines, and at most half way to the FRF's
// next listed mode on either side.
constexpr double kModeBandHalfWidths = 4.0;
constexpr double kModeBandMinLines = 15.0;

Band band_of_mode(const FrfRecord& frf, const std::vector<ModeEstimate>& modes, const ModeEstimate& m) {
  const double fn = m.natural_frequency_hz;
  const double spacing = (frf.frequency_hz.back() - frf.frequency_hz.front()) /
                         static_cast<double>(std::max<std::size_t>(1, frf.frequency_hz.size() - 1));
  const double half = std::max(kModeBandHalfWidths * 2.0 * m.damping_ratio * fn, kModeBandMinLines * spacing);
  Band b{fn - half, fn + half};
  for (const ModeEstimate& q : modes) {
    const double fq = q.natural_frequency_hz;
    if (fq < fn) b.low_hz = std::max(b.low_hz, 0.5 * (fq + fn));
    if (fq > fn) b.high_hz = std::min(b.high_hz, 0.5 * (fq + fn));
  }
  return b;
}

// Modes that are no FRF's dominant one (each FRF's other resonances, its `modes`) seed groups
// of their own, identified again in a band around the mode (issue 21 item 6: every mode).
void seed_other_modes(std::span<const FrfRecord> frfs, const IdentifyOptions& opt, const std::vector<Own>& own,
                      std::deque<Own>& extra, std::vector<ModeGroup>& groups) {
  for (const Own& o : own) {
    for (const ModeEstimate& m : o.id.modes) {
      const auto near = [&](double f) { return detail::same_mode_frequency(f, m.natural_frequency_hz); };
      if (std::any_of(groups.begin(), groups.end(), [&](const ModeGroup& g) {
            return near(g.rep->id.recommended.natural_frequency_hz);
          }))
        continue;
      IdentifyOptions in_band = opt;
      in_band.band = band_of_mode(frfs[o.index], o.id.modes, m);
      if (!in_band.model) in_band.model = parse_frf_model(o.id.model);
      auto id = identify_frf(frfs[o.index], in_band);
      if (!id || id->status != Status::kOk) continue;
      id->channel = o.id.channel;
      id->model_source = o.id.model_source;
      if (!near(id->recommended.natural_frequency_hz)) continue;
      extra.push_back({o.index, std::move(*id)});
      groups.push_back({});
      groups.back().rep = &extra.back();
      groups.back().members.push_back(&extra.back());
      groups.back().dominant_somewhere = false;
    }
  }
}

bool has_member_of(const ModeGroup& g, std::size_t index) {
  return std::any_of(g.members.begin(), g.members.end(), [&](const Own* m) { return m->index == index; });
}

// The modes: the FRFs' dominant modes grouped by frequency, then their other resonances; each
// group gains the FRFs it has no member of, fitted in the band of the group's best-determined
// member (`extra` holds those identifications; std::deque keeps them in place).
std::vector<ModeGroup> mode_groups(std::span<const FrfRecord> frfs, const IdentifyOptions& opt,
                                   const std::vector<Own>& own, std::deque<Own>& extra) {
  std::vector<ModeGroup> groups;
  for (const Own& o : own) {
    auto it = std::find_if(groups.begin(), groups.end(), [&](const ModeGroup& g) { return same_mode(g.rep->id, o.id); });
    if (it == groups.end()) {
      groups.push_back({});
      it = groups.end() - 1;
      it->rep = &o;
    }
    it->members.push_back(&o);
    if (detail::relative_error(o.id.recommended) < detail::relative_error(it->rep->id.recommended)) it->rep = &o;
  }
  seed_other_modes(frfs, opt, own, extra, groups);
  if (groups.size() < 2) return groups;
  for (ModeGroup& g : groups) {
    for (const Own& o : own) {
      if (has_member_of(g, o.index) || !g.rep->id.band) continue;
      IdentifyOptions in_band = opt;
      in_band.band = g.rep->id.band;
      if (!in_band.model) in_band.model = parse_frf_model(o.id.model);
      auto id = identify_frf(frfs[o.index], in_band);
      if (!id || !same_mode(g.rep->id, *id)) continue;
      id->channel = o.id.channel;
      id->model_source = o.id.model_source;
      extra.push_back({o.index, std::move(*id)});
      g.members.push_back(&extra.back());
    }
  }
  return groups;
}

// A mode's share of the record: over the FRFs, its peak |G shape(1)| over the FRF's largest
// mode peak (each FRF counts its dominant mode 1); the top level is the group of the largest
// among the modes that are some FRF's own dominant one (the most prominent peak of |H|).
std::size_t dominant_group(const std::vector<ModeGroup>& groups, std::span<const FrfRecord> frfs,
                           const std::vector<Own>& own) {
  if (groups.size() < 2) return 0;
  std::vector<std::vector<double>> peak(groups.size(), std::vector<double>(frfs.size(), 0.0));
  for (std::size_t m = 0; m < groups.size(); ++m) {
    for (const Own* o : groups[m].members) {
      const Estimate& e = o->id.recommended;
      const double g = std::hypot(number_of(e, "gain_re"), number_of(e, "gain_im"));
      const FrfModel model = parse_frf_model(o->id.model).value_or(FrfModel::kReceptance);
      const double p = g * std::abs(frf_shape(model, 1.0, e.damping_ratio));
      if (std::isfinite(p)) peak[m][o->index] = p;
    }
  }
  std::size_t best = 0;
  double best_share = -1.0;
  for (std::size_t m = 0; m < groups.size(); ++m) {
    if (!groups[m].dominant_somewhere) continue;  // the top level is some FRF's dominant mode
    double share = 0.0;
    for (const Own& o : own) {
      double top = 0.0;
      for (std::size_t q = 0; q < groups.size(); ++q) top = std::max(top, peak[q][o.index]);
      if (top > 0.0) share += peak[m][o.index] / top;
    }
    if (share > best_share) best_share = share, best = m;
  }
  return best;
}

ModeEstimate group_mode(const ModeGroup& g) {
  ModeEstimate e = detail::mode_of(g.joint ? *g.joint : g.rep->id.recommended);
  e.residue = g.residue;
  for (std::size_t k = 0; k < g.residue.size(); ++k) {
    e.amplitude.push_back(std::abs(g.residue[k]));
    if (g.joint) continue;
    for (const Own* o : g.members) {  // no global fit: each FRF's own gain
      if (o->index != k) continue;
      const Complex gk(number_of(o->id.recommended, "gain_re"), number_of(o->id.recommended, "gain_im"));
      e.residue[k] = gk;
      e.amplitude[k] = std::abs(gk);
    }
  }
  return e;
}

// Each channel's modes: its own estimate of every group's mode it shows, by frequency.
void channel_modes(const std::vector<ModeGroup>& groups, Identification& id, const std::vector<Own>& own) {
  for (std::size_t c = 0; c < own.size(); ++c) {
    std::vector<ModeEstimate> modes;
    for (const ModeGroup& g : groups) {
      for (const Own* o : g.members) {
        if (o->index == own[c].index) modes.push_back(detail::mode_of(o->id.recommended));
      }
    }
    detail::sort_by_frequency(modes);
    id.channels[c].modes = std::move(modes);
  }
}

// The pairs of one group's members that disagree.
std::vector<std::string> group_disagreements(const ModeGroup& g) {
  std::vector<ChannelResult> ch;
  for (const Own* o : g.members) ch.push_back(channel_result(*o));
  return detail::disagreements(ch);
}

// The top level from the groups: the dominant one's global fit (its band, curves and model are
// those of its best-determined FRF), every group's mode in `modes`.
Identification combined(std::span<const FrfRecord> frfs, const std::vector<Own>& own,
                        std::vector<ModeGroup>& groups, std::vector<std::string>& warnings) {
  const std::size_t d = dominant_group(groups, frfs, own);
  const ModeGroup& top = groups[d];
  Identification id = top.rep->id;
  for (const Own& o : own) id.channels.push_back(channel_result(o));
  channel_modes(groups, id, own);
  for (const ModeGroup& g : groups) {
    for (const auto& w : g.warnings) warnings.push_back(w);
    for (auto& w : group_disagreements(g)) warnings.push_back(std::move(w));
  }
  if (top.joint) {
    id.recommended = *top.joint;
    id.estimates.insert(id.estimates.begin(), *top.joint);
    // The global fit's solver account; R^2, NRMSE and residual rms stay the best FRF's own.
    id.fit.converged = top.fit.converged;
    id.fit.termination = top.fit.termination;
    id.fit.iterations = top.fit.iterations;
    id.fit.residuals = top.fit.residuals;
    id.fit.parameters = top.fit.parameters;
    id.fit.weighted_cost = top.fit.weighted_cost;
    if (top.suspect) add_suspicion(id, Suspicion::kChannelsDisagree);
  }
  id.modes.clear();
  for (const ModeGroup& g : groups) id.modes.push_back(group_mode(g));
  detail::sort_by_frequency(id.modes);
  if (groups.size() > 1)
    warnings.push_back("the FRFs hold " + std::to_string(groups.size()) + " modes (`modes`); the top level is the one "
                       "of the largest share of the FRFs' peaks, near " +
                       num(id.recommended.natural_frequency_hz, 5) + " Hz");
  return id;
}

}  // namespace

Expected<Identification> identify_frfs(std::span<const FrfRecord> frfs, const IdentifyOptions& options) {
  IdentifyOptions with_curves = options;
  with_curves.keep_curves = true;  // the global fit reads each FRF's band from its curves
  std::vector<Own> own;
  std::vector<std::string> warnings;
  std::optional<Error> first_error;
  for (std::size_t k = 0; k < frfs.size(); ++k) {
    auto id = identify_frf(frfs[k], with_curves);
    if (!id) {
      if (!first_error) first_error = id.error();
      warnings.push_back("FRF " + frfs[k].name + " not identified: " + id.error().message);
      continue;
    }
    own.push_back({k, std::move(*id)});
  }
  if (own.empty()) {
    return std::unexpected(first_error.value_or(
        Error{ErrorCode::kNotIdentifiable, "no FRF to identify", frfs.empty() ? "" : frfs.front().source}));
  }
  if (!options.model) common_shape(frfs, with_curves, own, warnings);
  for (const Own& o : own) {
    for (const auto& w : o.id.warnings) warnings.push_back(o.id.channel + ": " + w);
  }
  std::deque<Own> extra;
  std::vector<ModeGroup> groups = mode_groups(frfs, with_curves, own, extra);
  for (ModeGroup& g : groups) global_fit(frfs, options, g);
  Identification id = combined(frfs, own, groups, warnings);
  std::string names;
  for (const Own& o : own) names += (names.empty() ? "" : ", ") + o.id.channel;
  id.channel = names;
  if (!options.keep_curves) id.curves = Curves{};
  if (options.mass_kg)
    id.physical = physical_parameters(*options.mass_kg, id.recommended.natural_frequency_hz,
                                      id.recommended.damping_ratio,
                                      id.recommended.natural_frequency_hz_std,
                                      id.recommended.damping_ratio_std);
  id.warnings = std::move(warnings);
  if (id.recommended.method == "joint_frf_fit") {
    id.report = "global fit of " + std::to_string(own.size()) + " FRFs (" + names + "): f_n = " +
                num(id.recommended.natural_frequency_hz, 7) + " Hz, zeta = " + num(id.recommended.damping_ratio, 5) +
                " (" + std::to_string(groups.size()) + " mode(s))";
  }
  qualify(id);
  return id;
}

}  // namespace sdofid
