#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "sdofid/core/error.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid {

/// "ok" or "suspect": the display name of a Status (JSON "status", reports).
[[nodiscard]] std::string_view status_name(Status s) noexcept;

/// "viscous", "coulomb" or "amplitude_dependent" (JSON "damping_model").
[[nodiscard]] std::string_view damping_model_name(DampingModel m) noexcept;

/// The warnings as printed: the route's warnings, then the display text of each suspicion
/// (suspicion_text, sdofid/pipeline/qualify.hpp).
[[nodiscard]] std::vector<std::string> displayed_warnings(const Identification& id);

/// The JSON object of an identification (the output contract of `sdof-id --json`, see
/// README.md "JSON fields"): natural_frequency_hz, natural_frequency_hz_std, damping_ratio,
/// damping_ratio_std, damped_frequency_hz, method, kind, status ("ok"/"suspect"),
/// suspect_reasons[] (suspicion_code), estimates[], fit{}, window_s[], sample_rate_hz, samples,
/// warnings[] (displayed_warnings), ... Non-finite numbers are written as null.
/// indent < 0 writes one line.
[[nodiscard]] std::string to_json(const Identification& id, int indent = 2);

/// {"file": ..., "error": ..., "line": ..., "column": ..., "exit_code": ...} for a failed record.
[[nodiscard]] std::string error_to_json(const Error& error, int indent = 2);

/// The readable report: an aligned table of every estimate with +- standard errors,
/// the fit quality, the window, and the warnings.
[[nodiscard]] std::string format_report(const Identification& id);

}  // namespace sdofid
