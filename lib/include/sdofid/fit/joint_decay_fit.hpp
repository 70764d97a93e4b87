// The joint free-decay fit of several channels that see the same modes (issue 21, item 3).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "sdofid/core/error.hpp"
#include "sdofid/fit/decay_fit.hpp"

namespace sdofid {

/// One channel of a joint fit: its analysed window and its noise level.
struct JointDecayChannel {
  std::span<const double> time_s;  ///< the channel's window (its own start t0_c)
  std::span<const double> x;
  double noise_std = 1.0;  ///< sigma_c: the residuals are weighted by 1 / sigma_c
  bool fit_drift = false;  ///< model a linear drift c1 (t - t0_c) besides the offset
};

/// Options of fit_joint_decay.
struct JointDecayFitOptions {
  /// The modes (f_n, zeta shared by every channel), the first the one of interest. Must be set.
  std::vector<ModeGuess> modes;
  /// Levenberg-Marquardt iteration limit.
  int max_iterations = 100;
  /// Channels longer than this are fitted on an evenly strided subset (at least 4 samples a
  /// period of the fastest mode); the standard errors are then those of the subset's.
  std::size_t max_samples_per_channel = std::size_t{1} << 14;
  /// Re-weight once by each channel's residual rms under the joint model, and refit.
  bool reweight = true;
};

/// One channel's own part of the joint model.
struct JointChannelFit {
  std::vector<double> amplitude;  ///< per mode: sqrt(a^2 + (b / w_d)^2), the initial envelope
  std::vector<double> phase_rad;  ///< per mode: atan2(-b / w_d, a), x ~ A e^{-sigma t} cos(w_d t + phase)
  double offset = 0.0;
  double drift_per_s = 0.0;
  double noise_std = 0.0;     ///< the weight used (sigma_c)
  double residual_rms = 0.0;  ///< rms of the channel's residual under the joint model
  std::size_t samples = 0;    ///< fitted samples (after striding)
};

/// Result of fit_joint_decay, in the spirit of ceres::Solver::Summary.
struct JointDecayFitResult {
  std::vector<ModeFit> modes;  ///< shared f_n, zeta and their standard errors (d0, v0 unset)
  std::vector<JointChannelFit> channels;
  double correlation_fn_zeta = 0.0;  ///< of the first mode
  bool converged = false;
  bool covariance_ok = false;
  std::string termination;
  int iterations = 0;
  std::size_t residuals = 0;
  std::size_t parameters = 0;
  double chi2_per_dof = 0.0;  ///< sum (r / sigma_c)^2 / (N - P): near 1 when the model fits
};

/// Weighted least squares over every channel c (THEORY.md sections 2 and 7):
///
///     x_c(t) = c0_c + c1_c (t - t0_c) + sum_m [ a_cm EC_m(t - t0_c) + b_cm ES_m(t - t0_c) ]
///
/// minimising sum_c sum_i ((x_c(t_i) - data) / sigma_c)^2, with ln w_n and ln zeta of each mode
/// shared by all channels (one Ceres parameter block) and the amplitudes, offset and drift of
/// each channel its own block, started by a linear solve at the start modes. Standard errors from
/// ceres::Covariance of the shared block (detail::compute_covariance), scaled by the weighted
/// residual variance chi^2 / (N - P). Errors: kInvalidArgument for no channel, no mode, a bad
/// start or mismatched spans; kNotIdentifiable for too few samples.
[[nodiscard]] Expected<JointDecayFitResult> fit_joint_decay(
    std::span<const JointDecayChannel> channels, const JointDecayFitOptions& options);

}  // namespace sdofid
