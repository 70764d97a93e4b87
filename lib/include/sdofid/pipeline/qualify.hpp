// How far a result can be trusted: the status rules (the first rule: no confident wrong number).
#pragma once

#include <string_view>

#include "sdofid/pipeline/identify.hpp"

namespace sdofid {

/// A short stable identifier of a suspicion, e.g. "damping_at_bound" (the JSON
/// "suspect_reasons").
[[nodiscard]] std::string_view suspicion_code(Suspicion s) noexcept;

/// One sentence saying why the result is suspect (the warning the report and JSON print).
[[nodiscard]] std::string_view suspicion_text(Suspicion s) noexcept;

/// Adds `s` to id.suspicions (once) and marks the result suspect.
void add_suspicion(Identification& id, Suspicion s);

/// The rules every route shares, on the recommended estimate; then sets id.status (kSuspect
/// exactly when id.suspicions is not empty). Idempotent. Suspect when
/// - zeta < kDampingFloor (a fit whose damping ran to its lower bound: about 0);
/// - f_n lies outside the analysed band (FRFs: its edge is a bound of the search);
/// - a standard error of f_n or zeta is zero or NaN (no covariance; +inf, unbounded, claims
///   nothing and is left to the route's warning);
/// - the recommended fit did not converge;
/// - the time fit and the log-decrement regression disagree on zeta by more than
///   kDisagreeSigmas combined standard errors and kDisagreeRelative of zeta.
void qualify(Identification& id);

/// Below this zeta a fitted damping is taken as sitting at zero, the bound of every search:
/// no field record of the kinds sdofid reads has zeta under 1e-4 resolved by its length
/// (zeta w_n T >= 1 would need 1600 cycles at zeta 1e-4), so 1e-5 is far below any real one.
inline constexpr double kDampingFloor = 1e-5;
/// Estimators disagree: |z1 - z2| > 5 sqrt(s1^2 + s2^2) (a 5-sigma event under agreement,
/// 6e-7 two-sided) and more than 10 % of zeta (the decays' zeta tolerance: smaller differences
/// change no decision).
inline constexpr double kDisagreeSigmas = 5.0;
inline constexpr double kDisagreeRelative = 0.10;

}  // namespace sdofid
