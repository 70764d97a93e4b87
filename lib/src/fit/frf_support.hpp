// Private: what the FRF fits share (the single-FRF fit fit_frf and the joint fit of several FRFs
// fit_joint_frf): the shape with its derivatives, and the test that says when the noise grows
// with |H| (then the sandwich covariance widens the standard errors of f_n and zeta).
#pragma once

#include <complex>
#include <cstddef>
#include <span>

#include "sdofid/model/oscillator.hpp"

namespace sdofid::detail {

/// shape(Omega; zeta) = N / D and its derivatives in Omega and zeta,
/// D = 1 - Omega^2 + i 2 zeta Omega (THEORY.md section 4).
struct ShapeEval {
  std::complex<double> h, dh_dw, dh_dz;
};

/// The shape of `model` at Omega = `w` with its derivatives (THEORY.md section 4, Table 1).
[[nodiscard]] ShapeEval shape_with_derivatives(FrfModel model, double w, double z) noexcept;

/// chi^2(1) beyond 10.83 has probability 0.1 % under constant noise (chi^2 table): the
/// Breusch-Pagan test's level, so that white-noise FRFs keep s^2 (J^T J)^-1 (the bound-attaining
/// standard errors) in 999 of 1000.
inline constexpr double kHeteroscedasticChi2 = 10.83;
/// A sandwich standard error over twice the classical one (variance 4x) is no scatter of the
/// sandwich under constant noise (its mean std ratio there is 1.0-1.4: frf_fit_test's
/// efficiency configurations), but the noise's growth with |H|.
inline constexpr double kSandwichRatio = 2.0;

/// Koenker's studentised Breusch-Pagan test that the noise grows with |H|: n R^2 of the
/// regression of each line's squared residual (the sum over its `group_size` residuals) on
/// |y_j|^2 (the data's), chi^2(1) under constant noise; true beyond kHeteroscedasticChi2.
[[nodiscard]] bool noise_grows_with_magnitude(std::span<const std::complex<double>> y,
                                              std::span<const double> residuals,
                                              std::size_t group_size) noexcept;

}  // namespace sdofid::detail
