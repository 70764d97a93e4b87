#include "sdofid/output/report.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "output/format.hpp"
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

ordered_json mode_json(const ModeEstimate& m) {
  ordered_json j;
  j["natural_frequency_hz"] = num(m.natural_frequency_hz);
  j["natural_frequency_hz_std"] = num(m.natural_frequency_hz_std);
  j["damping_ratio"] = num(m.damping_ratio);
  j["damping_ratio_std"] = num(m.damping_ratio_std);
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

std::string dump(const ordered_json& j, int indent) {
  return j.dump(indent < 0 ? -1 : indent, ' ', false, ordered_json::error_handler_t::replace);
}

using detail::fmt;

std::string pad(std::string s, std::size_t w, bool right = false) {
  if (s.size() >= w) return s;
  return right ? std::string(w - s.size(), ' ') + s : s + std::string(w - s.size(), ' ');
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
  if (!id.model.empty()) j["model"] = id.model;
  ordered_json est = ordered_json::array();
  for (const auto& e : id.estimates) est.push_back(estimate_json(e));
  j["estimates"] = std::move(est);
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
    j["damping_n_s_per_m"] = num(id.physical->damping_n_s_per_m);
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
  if (!id.channel.empty()) out += ", " + id.channel;
  if (!id.model.empty()) out += ", model " + id.model;
  out += ")\n\n";
  out += "  natural frequency  f_n  = " + fmt("%.6g", r.natural_frequency_hz) + " +- " +
         fmt("%.2g", r.natural_frequency_hz_std) + " Hz\n";
  out += "  damping ratio      zeta = " + fmt("%.5g", r.damping_ratio) + " +- " +
         fmt("%.2g", r.damping_ratio_std) + "\n";
  out += "  damped frequency   f_d  = " + fmt("%.6g", r.damped_frequency_hz) + " Hz\n";
  if (id.physical) {
    out += "  stiffness          k    = " + fmt("%.6g", id.physical->stiffness_n_per_m) + " N/m  (mass " +
           fmt("%g", *id.mass_kg) + " kg)\n";
    out += "  damping coeff.     c    = " + fmt("%.6g", id.physical->damping_n_s_per_m) + " N s/m\n";
  }
  out += "  recommended: " + r.method + "\n";
  out += "  status: " + std::string(id.status == Status::kSuspect
                                        ? "SUSPECT (the warnings say why; exit code 6)"
                                        : "ok") +
         "\n\n";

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
