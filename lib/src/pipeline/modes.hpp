// Private: the modes of a fitted decay as Identification::modes lists them (issue 21, item 6).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "sdofid/fit/decay_fit.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid::detail {

/// The initial envelope of a fitted mode: sqrt(d0^2 + ((v0 + zeta w_n d0) / w_d)^2)
/// (THEORY.md section 2, eq. 60); |d0| + |v0| / w_n when not under-damped.
[[nodiscard]] double mode_amplitude(const ModeFit& mode) noexcept;

/// Every mode of a decay fit (the identified one and the nuisance modes the F test admitted),
/// with its amplitude in the one channel, sorted by frequency.
[[nodiscard]] std::vector<ModeEstimate> decay_fit_modes(const DecayFitResult& fit);

/// hypot(std(f_n) / f_n, std(zeta) / zeta): how well an estimate is determined (infinite when
/// a standard error is missing or unbounded), to choose between estimates.
[[nodiscard]] double relative_error(const Estimate& estimate) noexcept;

/// |a - b| / hypot(sa, sb): how many combined standard errors apart two estimates of one
/// quantity are; 0 when the combined error is zero, missing or unbounded, or a value is NaN.
[[nodiscard]] double sigmas_apart(double a, double sa, double b, double sb) noexcept;

/// The larger of the f_n and zeta differences of two estimates, in combined standard errors
/// (sigmas_apart of each).
[[nodiscard]] double sigmas_apart(const Estimate& a, const Estimate& b) noexcept;

/// The four numbers of an estimate as a mode (no amplitude).
[[nodiscard]] ModeEstimate mode_of(const Estimate& estimate);

/// An estimate named `method` with a fitted mode's four numbers and f_d (no numbers, no note).
[[nodiscard]] Estimate mode_fit_estimate(const ModeFit& mode, std::string method);

/// The estimator-specific number `name` of an estimate (Estimate::numbers), NaN when absent.
[[nodiscard]] double number_of(const Estimate& estimate, std::string_view name) noexcept;

/// Sorts modes by frequency.
void sort_by_frequency(std::vector<ModeEstimate>& modes);

/// Two poles are one mode when |f_a - f_b| <= 5 % of the lower (the grouping rule of the FRF
/// routes: a table's resonances, and the modes of several FRFs).
[[nodiscard]] bool same_mode_frequency(double a_hz, double b_hz) noexcept;

}  // namespace sdofid::detail
