// The global (joint) fit of several FRFs of one structure: the poles shared, one residue per FRF
// and mode (issue 21, items 5 and 6).
#pragma once

#include <complex>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "sdofid/core/error.hpp"
#include "sdofid/fit/decay_fit.hpp"
#include "sdofid/model/oscillator.hpp"

namespace sdofid {

/// One FRF of a joint fit: its lines, their noise and the terms of its own model.
struct JointFrfChannel {
  std::span<const double> frequency_hz;             ///< lines with f <= 0 are left out
  std::span<const std::complex<double>> response;   ///< H(f) (|H| in the real part without phase)
  /// sigma_j per line and real component, in the FRF's units: the residuals are weighted by
  /// 1 / sigma_j, so the channels' relative levels matter (their overall scale does not: the
  /// standard errors are scaled by the weighted residual variance).
  std::vector<double> noise_std;
  FrfModel model = FrfModel::kReceptance;  ///< the FRF's own shape (THEORY.md section 4)
  bool magnitude_only = false;  ///< fit |sum_m G_m shape_m| to |H| (gains real)
  bool conjugate = false;       ///< fit conj(H): data in the opposite sign convention
  bool real_gain = false;       ///< every G_m real (phase 0 or 180 deg)
  bool residual_terms = false;  ///< upper and lower residual terms U x^p + L x^(p-2)
};

/// Options of fit_joint_frf.
struct JointFrfFitOptions {
  /// The start of every mode (f_n, zeta shared by all channels), the first the one of interest.
  /// Must not be empty; every value > 0.
  std::vector<ModeGuess> modes;
  /// Levenberg-Marquardt iteration limit.
  int max_iterations = 100;
};

/// One FRF's own part of the joint model.
struct JointFrfChannelFit {
  std::vector<std::complex<double>> gain;  ///< G_cm per mode, in the FRF's units (the residue)
  std::complex<double> upper_residual;     ///< U_c (0 unless fitted)
  std::complex<double> lower_residual;     ///< L_c (0 unless fitted)
  double reference_frequency_hz = 0.0;     ///< f_ref of the residual terms: the first mode's start
  std::size_t lines = 0;                   ///< lines fitted
  double chi2_per_dof = std::numeric_limits<double>::quiet_NaN();  ///< its weighted residuals'
};

/// Result of fit_joint_frf, in the spirit of ceres::Solver::Summary.
struct JointFrfFitResult {
  std::vector<ModeFit> modes;  ///< shared f_n, zeta and their standard errors (d0, v0 unset)
  std::vector<JointFrfChannelFit> channels;
  double correlation_fn_zeta = std::numeric_limits<double>::quiet_NaN();  ///< of the first mode
  bool converged = false;
  bool covariance_ok = false;    ///< false: no standard errors (NaN)
  bool heteroscedastic = false;  ///< the standard errors were widened by the sandwich
  std::string termination;
  int iterations = 0;
  std::size_t residuals = 0;
  std::size_t parameters = 0;
  double weighted_cost = std::numeric_limits<double>::quiet_NaN();  ///< 1/2 sum (r_j / sigma_j)^2
  double chi2_per_dof = std::numeric_limits<double>::quiet_NaN();   ///< 2 cost / (N - P)
};

/// Weighted least squares over every FRF c and line j (THEORY.md sections 4, 5 and 7):
///
///     H_c(f) = sum_m G_cm shape_c(f / f_nm; zeta_m) + U_c x^p + L_c x^(p-2),  x = f / f_ref,
///
/// residuals (Re, Im) of (model - data) / sigma_cj (or |model| - |H| without phase), with
/// ln f_nm and ln zeta_m shared by all FRFs (one Ceres parameter block, f_n bounded by
/// [f_min / 2, 2 f_max] of the lines, zeta by [1e-8, 3]) and the residues G_cm and residual terms
/// of each FRF its own block, started by a linear solve at the start modes. Standard errors of
/// f_n and zeta: detail::compute_covariance of the shared block scaled by the weighted residual
/// variance 2 cost / (N - P), as fit_frf's; where the noise grows with |H| (a Breusch-Pagan test
/// of any FRF's residuals) or the sandwich's std exceeds twice that, the larger of it and the
/// heteroscedasticity-consistent sandwich's (detail::sandwich_covariance, one group per line).
/// Errors: kInvalidArgument for no channel, no mode, a bad start or mismatched spans, or fewer
/// residuals than parameters + 1.
[[nodiscard]] Expected<JointFrfFitResult> fit_joint_frf(std::span<const JointFrfChannel> channels,
                                                        const JointFrfFitOptions& options);

}  // namespace sdofid
