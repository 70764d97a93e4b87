#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "sdofid/core/error.hpp"

namespace sdofid {

/// Initial values of one mode of the free-decay model.
struct ModeGuess {
  double natural_frequency_hz = 0.0;
  double damping_ratio = 0.0;
};

/// Options of the nonlinear free-decay fit.
struct DecayFitOptions {
  /// The mode to identify, and weaker modes fitted alongside as nuisance (isolation of the
  /// dominant mode without filtering). Must be set.
  ModeGuess initial;
  std::vector<ModeGuess> extra_modes;
  /// Model a linear drift c1 (t - t0) besides the offset c0.
  bool fit_drift = false;
  /// Levenberg-Marquardt iteration limit.
  int max_iterations = 100;
  /// Relative tolerance on the cost change (Ceres function_tolerance).
  double function_tolerance = 1e-15;
  /// For a start already near the optimum (a refit of part of a record from the whole
  /// record's optimum): no Ceres trust-region search, only damped Gauss-Newton steps on all
  /// samples from `initial` (at most six, one pass over the samples a trial). Converged when
  /// the remaining step is below 1 % of a standard error; otherwise not converged.
  bool gauss_newton_only = false;
};

/// One fitted mode.
struct ModeFit {
  double natural_frequency_hz = 0.0;
  double natural_frequency_hz_std = 0.0;
  double damping_ratio = 0.0;
  double damping_ratio_std = 0.0;
  double initial_displacement = 0.0;  ///< d0 at the window start
  double initial_velocity = 0.0;      ///< v0 at the window start
};

/// Result of fit_free_decay, in the spirit of ceres::Solver::Summary.
struct DecayFitResult {
  ModeFit mode;                  ///< the identified mode
  std::vector<ModeFit> extra_modes;
  double offset = 0.0;           ///< c0
  double drift_per_s = 0.0;      ///< c1
  double correlation_fn_zeta = 0.0;
  bool converged = false;
  bool covariance_ok = false;    ///< false: standard errors could not be computed (NaN)
  std::string termination;       ///< solver message
  int iterations = 0;
  std::size_t residuals = 0;
  std::size_t parameters = 0;
  double r_squared = 0.0;
  double nrmse = 0.0;
  double residual_rms = 0.0;     ///< sqrt(RSS / (N - p)), the noise estimate
  double start_time_s = 0.0;     ///< t0 of the model
};

/// Ceres Levenberg-Marquardt fit of the free response (THEORY.md section 2) to x(t):
///
///     x(t) = c0 + c1 (t - t0) + sum_m [ a_m EC_m(t - t0) + b_m ES_m(t - t0) ]
///
/// with EC, ES the regime-independent basis of free_basis (so zeta >= 1 is fitted too), the
/// parameters ln w_n and ln zeta of each mode (positive by construction) and the linear
/// amplitudes as nuisance parameters, started by a linear least-squares solve for the amplitudes.
/// Standard errors come from ceres::Covariance scaled by the residual variance RSS / (N - p),
/// computed on the problem compressed to its P x P normal equations (the same (J^T J)^+).
/// Records of more than 2^12 samples: Ceres fits an evenly strided subset (at least 4 samples
/// a period), then Gauss-Newton passes over every sample (streamed, no Jacobian stored) polish
/// the estimate until the remaining step is below 0.01 standard error. On uniformly spaced
/// times (within 1 % of a sample interval) the basis is evaluated by complex recurrence.
[[nodiscard]] Expected<DecayFitResult> fit_free_decay(std::span<const double> time_s,
                                                      std::span<const double> x,
                                                      const DecayFitOptions& options);

/// The fitted model evaluated at `time_s` (for plots and residuals).
[[nodiscard]] std::vector<double> evaluate_free_decay(const DecayFitResult& fit,
                                                      std::span<const double> time_s);

/// Residual sum of squares of the best linear fit of offset (+ drift) and the amplitudes of
/// one mode with fixed (f_n, zeta): the variable-projection profile used to start the fit.
[[nodiscard]] double profile_rss(std::span<const double> time_s, std::span<const double> x,
                                 double natural_frequency_hz, double damping_ratio, bool drift);

}  // namespace sdofid
