#include "sdofid/output/report.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "output/format.hpp"
#include "sdofid/pipeline/classify.hpp"
#include "sdofid/pipeline/qualify.hpp"

namespace sdofid {

std::string_view status_name(Status s) noexcept {
  return s == Status::kSuspect ? "suspect" : "ok";
}

std::string_view damping_model_name(DampingModel m) noexcept {
  switch (m) {
    case DampingModel::kViscous: return "viscous";
    case DampingModel::kCoulomb: return "coulomb";
    case DampingModel::kAmplitudeDependent: return "amplitude_dependent";
  }
  return "viscous";
}

namespace {

using nlohmann::ordered_json;

ordered_json num(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

ordered_json estimate_json(const Estimate& e) {
  ordered_json j;
  j["method"] = e.method;
  j["natural_frequency_hz"] = num(e.natural_frequency_hz);
  j["natural_frequency_hz_std"] = num(e.natural_frequency_hz_std);
  j["damping_ratio"] = num(e.damping_ratio);
  j["damping_ratio_std"] = num(e.damping_ratio_std);
  j["damped_frequency_hz"] = num(e.damped_frequency_hz);
  j["valid"] = e.valid;
  if (!e.note.empty()) j["note"] = e.note;
  for (const auto& [name, value] : e.numbers) j[name] = num(value);
  for (const auto& s : e.series) {
    ordered_json a = ordered_json::array();
    for (double v : s.values) a.push_back(num(v));
    j[s.name] = std::move(a);
  }
  return j;
}

void put_numbers(ordered_json& j, const ModeEstimate& m) {
  j["natural_frequency_hz"] = num(m.natural_frequency_hz);
  j["natural_frequency_hz_std"] = num(m.natural_frequency_hz_std);
  j["damping_ratio"] = num(m.damping_ratio);
  j["damping_ratio_std"] = num(m.damping_ratio_std);
}

ordered_json mode_json(const ModeEstimate& m) {
  ordered_json j;
  put_numbers(j, m);
  return j;
}

ordered_json hits_json(const std::vector<HitResult>& hits) {
  ordered_json a = ordered_json::array();
  for (const HitResult& h : hits) {
    ordered_json j;
    j["start_s"] = num(h.start_s);
    j["end_s"] = num(h.end_s);
    j.update(mode_json(h.estimate));
    j["status"] = status_name(h.status);
    a.push_back(std::move(j));
  }
  return a;
}

ordered_json modes_json(const std::vector<ModeEstimate>& modes) {
  ordered_json a = ordered_json::array();
  for (const auto& m : modes) {
    ordered_json j;
    put_numbers(j, m);
    ordered_json amp = ordered_json::array();
    for (double v : m.amplitude) amp.push_back(num(v));
    j["amplitude"] = std::move(amp);
    if (!m.residue.empty()) {
      ordered_json res = ordered_json::array();
      for (const std::complex<double>& r : m.residue) res.push_back({num(r.real()), num(r.imag())});
      j["residue"] = std::move(res);
    }
    a.push_back(std::move(j));
  }
  return a;
}

ordered_json backbone_json(const std::vector<BackbonePoint>& points) {
  ordered_json a = ordered_json::array();
  for (const BackbonePoint& p : points) {
    ordered_json j;
    j["amplitude"] = num(p.amplitude);
    j.update(mode_json(p.estimate));
    a.push_back(std::move(j));
  }
  return a;
}

ordered_json channels_json(const std::vector<ChannelResult>& channels) {
  ordered_json a = ordered_json::array();
  for (const auto& c : channels) {
    ordered_json j;
    j["channel"] = c.channel;
    j["role"] = to_string(c.role);
    j["quantity"] = c.quantity;
    put_numbers(j, c.estimate);
    j["status"] = status_name(c.status);
    if (!c.model.empty()) {
      j["model"] = c.model;
      j["model_source"] = std::string(to_string(c.model_source));
    }
    if (!c.modes.empty()) j["modes"] = modes_json(c.modes);
    a.push_back(std::move(j));
  }
  return a;
}

ordered_json columns_json(const std::vector<ColumnBelief>& columns) {
  ordered_json a = ordered_json::array();
  for (const auto& c : columns) {
    ordered_json j;
    j["channel"] = c.channel;
    j["role"] = to_string(c.role);
    j["quantity"] = c.quantity;
    j["basis"] = c.basis;
    a.push_back(std::move(j));
  }
  return a;
}

std::string dump(const ordered_json& j, int indent) {
  return j.dump(indent < 0 ? -1 : indent, ' ', false, ordered_json::error_handler_t::replace);
}

using detail::fmt;

std::string pad(std::string s, std::size_t w, bool right = false) {
  if (s.size() >= w) return s;
  return right ? std::string(w - s.size(), ' ') + s : s + std::string(w - s.size(), ' ');
}

// "accelerance, from the names (unit '(m/s^2)/N')", "receptance, chosen by BIC (runner-up
// mobility, BIC +3.2)", "mobility, as given".
std::string model_text(const Identification& id) {
  std::string out = id.model;
  switch (id.model_source) {
    case ModelSource::kOption:
      return out + ", as given";
    case ModelSource::kNames:
    case ModelSource::kHeader:
      return out + ", from the " + (id.model_source == ModelSource::kNames ? "names" : "header") +
             (id.model_evidence.empty() ? "" : " (" + id.model_evidence + ")");
    case ModelSource::kCriterion:
      out += ", chosen by BIC";
      if (id.model_scores.size() > 1)
        out += " (runner-up " + std::string(to_string(id.model_scores[1].model)) + ", BIC " +
               fmt("%+.3g", id.model_scores[1].bic - id.model_scores[0].bic) + ")";
      return out;
    case ModelSource::kDefault:
      break;
  }
  return out + ", assumed";
}

std::string number_pm(const char* f, double v, const char* fs, double s) {
  std::string out = fmt(f, v);
  if (!std::isnan(s)) out += " +- " + fmt(fs, s);
  return out;
}

// What the tool believed of each column: "  columns: force_N force (unit), accel_g response,
// acceleration (unit)".
std::string columns_text(const Identification& id) {
  if (id.columns.empty()) return "";
  std::string out = "  columns:";
  for (std::size_t k = 0; k < id.columns.size(); ++k) {
    const ColumnBelief& c = id.columns[k];
    out += std::string(k ? "," : "") + " " + c.channel + " = " + std::string(to_string(c.role));
    if (!c.quantity.empty() && c.quantity != "force") out += ", " + c.quantity;
    out += " (by " + c.basis + ")";
  }
  return out + "\n\n";
}

std::string channels_text(const Identification& id) {
  if (id.channels.empty()) return "";
  const std::size_t wc = 22, wn = 26;
  std::string out = "  " + pad("channel", wc) + pad("f_n [Hz]", wn) + pad("zeta", wn) + "quantity\n";
  for (const auto& c : id.channels) {
    out += "  " + pad(c.channel, wc) +
           pad(number_pm("%.6g", c.estimate.natural_frequency_hz, "%.2g", c.estimate.natural_frequency_hz_std), wn) +
           pad(number_pm("%.5g", c.estimate.damping_ratio, "%.2g", c.estimate.damping_ratio_std), wn) +
           (c.quantity.empty() ? "-" : c.quantity) + "\n";
  }
  return out + "\n";
}

// The modes table, when the record holds more than one.
std::string modes_text(const Identification& id) {
  if (id.modes.size() < 2) return "";
  const std::size_t wn = 26;
  std::string out = "  " + pad("mode", 6) + pad("f_n [Hz]", wn) + pad("zeta", wn) + "amplitude\n";
  for (std::size_t k = 0; k < id.modes.size(); ++k) {
    const ModeEstimate& m = id.modes[k];
    std::string amp;
    for (double a : m.amplitude) amp += (amp.empty() ? "" : ", ") + fmt("%.3g", a);
    out += "  " + pad(std::to_string(k + 1), 6) +
           pad(number_pm("%.6g", m.natural_frequency_hz, "%.2g", m.natural_frequency_hz_std), wn) +
           pad(number_pm("%.5g", m.damping_ratio, "%.2g", m.damping_ratio_std), wn) + amp + "\n";
  }
  return out + "\n";
}

}  // namespace


std::vector<std::string> displayed_warnings(const Identification& id) {
  std::vector<std::string> out = id.warnings;
  for (const Suspicion s : id.suspicions) out.emplace_back(suspicion_text(s));
  return out;
}

std::string to_json(const Identification& id, int indent) {
  const Estimate& r = id.recommended;
  ordered_json j;
  if (!id.source.empty()) j["file"] = id.source;
  j["kind"] = id.kind;
  if (id.kind_source == KindSource::kOption) j["kind_source"] = "option";
  j["status"] = status_name(id.status);
  ordered_json reasons = ordered_json::array();
  for (const Suspicion s : id.suspicions) reasons.push_back(suspicion_code(s));
  j["suspect_reasons"] = std::move(reasons);
  if (!id.channel.empty()) j["channel"] = id.channel;
  j["method"] = r.method;
  j["natural_frequency_hz"] = num(r.natural_frequency_hz);
  j["natural_frequency_hz_std"] = num(r.natural_frequency_hz_std);
  j["damping_ratio"] = num(r.damping_ratio);
  j["damping_ratio_std"] = num(r.damping_ratio_std);
  j["damped_frequency_hz"] = num(r.damped_frequency_hz);
  if (!id.model.empty()) {
    j["model"] = id.model;
    j["model_source"] = std::string(to_string(id.model_source));
    if (!id.model_evidence.empty()) j["model_evidence"] = id.model_evidence;
    if (!id.model_scores.empty()) {
      ordered_json scores = ordered_json::array();
      for (const auto& s : id.model_scores)
        scores.push_back({{"model", std::string(to_string(s.model))}, {"bic", num(s.bic)}});
      j["model_scores"] = std::move(scores);
    }
  }
  ordered_json est = ordered_json::array();
  for (const auto& e : id.estimates) est.push_back(estimate_json(e));
  j["estimates"] = std::move(est);
  if (!id.modes.empty()) j["modes"] = modes_json(id.modes);
  if (!id.channels.empty()) j["channels"] = channels_json(id.channels);
  if (!id.columns.empty()) j["columns"] = columns_json(id.columns);
  ordered_json fit;
  fit["converged"] = id.fit.converged;
  fit["termination"] = id.fit.termination;
  fit["iterations"] = id.fit.iterations;
  fit["residuals"] = id.fit.residuals;
  fit["parameters"] = id.fit.parameters;
  fit["r_squared"] = num(id.fit.r_squared);
  fit["nrmse"] = num(id.fit.nrmse);
  fit["residual_rms"] = num(id.fit.residual_rms);
  j["fit"] = std::move(fit);
  j["window_s"] = ordered_json::array({num(id.window_start_s), num(id.window_end_s)});
  if (id.band) j["band_hz"] = ordered_json::array({num(id.band->low_hz), num(id.band->high_hz)});
  j["sample_rate_hz"] = num(id.sample_rate_hz);
  j["samples"] = id.samples;
  j["samples_used"] = id.samples_used;
  if (id.mass_kg) j["mass_kg"] = num(*id.mass_kg);
  if (id.physical) {
    j["stiffness_n_per_m"] = num(id.physical->stiffness_n_per_m);
    j["stiffness_n_per_m_std"] = num(id.physical->stiffness_std_n_per_m);
    j["damping_n_s_per_m"] = num(id.physical->damping_n_s_per_m);
    j["damping_n_s_per_m_std"] = num(id.physical->damping_std_n_s_per_m);
    j["critical_damping_n_s_per_m"] = num(id.physical->critical_damping_n_s_per_m);
  }
  if (id.kind == "free_decay") j["damping_model"] = damping_model_name(id.damping_model);
  if (!id.hits.empty()) j["hits"] = hits_json(id.hits);
  if (!id.backbone.empty()) j["backbone"] = backbone_json(id.backbone);
  j["warnings"] = displayed_warnings(id);
  return dump(j, indent);
}

std::string error_to_json(const Error& error, int indent) {
  ordered_json j;
  if (!error.file.empty()) j["file"] = error.file;
  j["error"] = error.message;
  if (error.line > 0) j["line"] = error.line;
  if (error.column > 0) j["column"] = error.column;
  j["exit_code"] = static_cast<int>(exit_code_for(error.code));
  return dump(j, indent);
}

std::string format_report(const Identification& id) {
  std::string out;
  const Estimate& r = id.recommended;
  out += "sdof-id: " + (id.source.empty() ? std::string("record") : id.source) + " (" + id.kind;
  if (id.kind_source == KindSource::kOption) out += " by --kind";
  if (!id.channel.empty()) out += ", " + id.channel;
  if (!id.model.empty()) out += ", model " + id.model;
  out += ")\n\n";
  out += "  natural frequency  f_n  = " + fmt("%.6g", r.natural_frequency_hz) + " +- " +
         fmt("%.2g", r.natural_frequency_hz_std) + " Hz\n";
  out += "  damping ratio      zeta = " + fmt("%.5g", r.damping_ratio) + " +- " +
         fmt("%.2g", r.damping_ratio_std) + "\n";
  out += "  damped frequency   f_d  = " + fmt("%.6g", r.damped_frequency_hz) + " Hz\n";
  if (id.physical) {
    out += "  stiffness          k    = " + fmt("%.6g", id.physical->stiffness_n_per_m) + " +- " +
           fmt("%.2g", id.physical->stiffness_std_n_per_m) + " N/m  (mass " + fmt("%g", *id.mass_kg) +
           " kg)\n";
    out += "  damping coeff.     c    = " + fmt("%.6g", id.physical->damping_n_s_per_m) + " +- " +
           fmt("%.2g", id.physical->damping_std_n_s_per_m) + " N s/m\n";
  }
  out += "  recommended: " + r.method + "\n";
  if (!id.model.empty()) out += "  model: " + model_text(id) + "\n";
  out += "  status: " + std::string(id.status == Status::kSuspect
                                        ? "SUSPECT (the warnings say why; exit code 6)"
                                        : "ok") +
         "\n\n";
  out += columns_text(id);
  out += channels_text(id);
  out += modes_text(id);

  const std::size_t wm = 26, wn = 26;
  out += "  " + pad("method", wm) + pad("f_n [Hz]", wn) + pad("zeta", wn) + "f_d [Hz]\n";
  for (const auto& e : id.estimates) {
    std::string f = fmt("%.6g", e.natural_frequency_hz);
    if (!std::isnan(e.natural_frequency_hz_std))
      f += " +- " + fmt("%.2g", e.natural_frequency_hz_std);
    std::string z = fmt("%.5g", e.damping_ratio);
    if (!std::isnan(e.damping_ratio_std)) z += " +- " + fmt("%.2g", e.damping_ratio_std);
    out += "  " + pad(e.method + (e.valid ? "" : " (invalid)"), wm) + pad(f, wn) + pad(z, wn) +
           fmt("%.6g", e.damped_frequency_hz) + "\n";
  }
  out += "\n  fit: " + std::string(id.fit.converged ? "converged" : "NOT converged") + " in " +
         std::to_string(id.fit.iterations) + " iterations, R^2 = " + fmt("%.6f", id.fit.r_squared) +
         ", NRMSE = " + fmt("%.3g", id.fit.nrmse) + ", residual rms = " + fmt("%.3g", id.fit.residual_rms) +
         "\n";
  if (id.kind == "frf") {
    out += "  lines: " + std::to_string(id.samples_used) + " of " + std::to_string(id.samples);
  } else {
    out += "  window: " + fmt("%.6g", id.window_start_s) + " .. " + fmt("%.6g", id.window_end_s) +
           " s (" + std::to_string(id.samples_used) + " of " + std::to_string(id.samples) +
           " samples at " + fmt("%.6g", id.sample_rate_hz) + " Hz)";
  }
  if (id.band) out += ", band " + fmt("%g", id.band->low_hz) + " .. " + fmt("%g", id.band->high_hz) + " Hz";
  out += "\n";
  for (const auto& w : displayed_warnings(id)) out += "  warning: " + w + "\n";
  return out;
}

}  // namespace sdofid
