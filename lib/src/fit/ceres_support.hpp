// Private: the one fit infrastructure every Ceres fit of the library shares around the solver
// (the time-series fit fit_free_decay, the FRF fit fit_frf, the sweep fit fit_sweep):
//   SolverSettings -> solve            the Levenberg-Marquardt solve, options set in one place
//                                      (glog silenced where the host has not initialised it)
//   compute_covariance                 (J^T J)^-1 only after a usable solve whose residuals and
//                                      Jacobian evaluate finite (THEORY.md section 7: the
//                                      covariance of a least-squares estimate is (J^T J)^-1 at
//                                      the optimum, scaled by the noise variance RSS / (N - p))
//   quality_numbers                    R^2, NRMSE and residual rms from RSS and SST
// Never call ceres::Solve or ceres::Covariance::Compute except through these.
//
// The one fallback: where no covariance can be computed (a failed solve, a non-finite Jacobian,
// or a covariance Ceres cannot compute), a fit reports covariance_ok = false and NaN standard
// errors; R^2 and NRMSE are NaN where the data are constant (SST = 0: undefined).
#pragma once

#include <Eigen/Dense>
#include <ceres/ceres.h>

#include <optional>

#include <utility>
#include <vector>

namespace sdofid::detail {

/// What a library fit chooses of ceres::Solver::Options; every fit also uses a trust-region
/// Levenberg-Marquardt minimizer on one thread, silent. Defaults: the FRF fit's.
struct SolverSettings {
  /// DENSE_QR for the FRF and sweep fits (a few parameters, at most a few thousand residuals);
  /// the decay fit's subsets of up to 2^12 samples take DENSE_NORMAL_CHOLESKY (see decay_fit.cpp).
  ceres::LinearSolverType linear_solver = ceres::DENSE_QR;
  int max_iterations = 100;           ///< ceres max_num_iterations
  double function_tolerance = 1e-15;  ///< relative cost change at convergence
  double parameter_tolerance = 1e-14; ///< relative step at convergence
  double gradient_tolerance = 1e-20;  ///< max-norm of the projected gradient at convergence
  /// Ceres' projected line search after each step of a bounded problem, at most this many
  /// iterations; -1 keeps Ceres' default (20), 0 takes the box-projected step as it is.
  int max_line_search_iterations = -1;
};

/// The ceres::Solver::Options of `settings`.
ceres::Solver::Options solver_options(const SolverSettings& settings);

/// ceres::Solve of `problem` with solver_options(settings), the solver's logging silenced first
/// (quiet_solver_logging): every Ceres fit of the library solves through here.
ceres::Solver::Summary solve(ceres::Problem& problem, const SolverSettings& settings);

/// Ceres logs through glog, which (not initialised by the host program) writes warnings such as
/// "Covariance matrix is near singular" straight to stderr. The library reports what matters in
/// its own warnings, so where the host has not initialised glog, its threshold is raised to
/// FATAL once per process; a host that initialised glog keeps its own settings.
void quiet_solver_logging();

/// True when a covariance may be computed at the problem's current parameters: the solve did
/// not fail (ceres::FAILURE means Ceres gave up, e.g. on a residual or Jacobian it could not
/// evaluate), and the residuals and the Jacobian evaluate, all finite. Ceres 2.1's
/// ceres::Covariance::Compute (DENSE_SVD) crashes inside Eigen's SVD on a non-finite Jacobian,
/// so no covariance is asked for unless this holds.
bool covariance_is_computable(ceres::Problem& problem, const ceres::Solver::Summary& summary);

/// The options of ceres::Covariance (DENSE_SVD, one thread). null_space_rank -1 takes the
/// pseudo-inverse (directions the data do not identify are dropped: the FRF fit's nuisance
/// gain and residual terms, the decay fit's extra modes); 0 refuses a rank-deficient J^T J
/// (the sweep fit, whose parameters are all of interest).
ceres::Covariance::Options covariance_options(int null_space_rank);

/// ceres::Covariance::Compute on `blocks`, only where covariance_is_computable holds; false
/// (nothing computed) otherwise, as for a covariance Ceres could not compute.
bool compute_covariance(ceres::Covariance& covariance,
                        const std::vector<std::pair<const double*, const double*>>& blocks,
                        ceres::Problem& problem, const ceres::Solver::Summary& summary);

/// The same for a problem that was not solved (a linearised problem built at an optimum found
/// otherwise): only the finite residuals and Jacobian are checked.
bool compute_covariance(ceres::Covariance& covariance,
                        const std::vector<std::pair<const double*, const double*>>& blocks,
                        ceres::Problem& problem);

/// The heteroscedasticity-consistent ("sandwich") covariance of a least-squares estimate at the
/// problem's current parameters, over the parameters of `blocks` in their order:
///   C = A^+ (sum_g J_g^T e_g e_g^T J_g) A^+,  A = J^T J,  e_g = (I - J_g A^+ J_g^T)^-1 r_g,
/// the sum over groups g of `group_size` consecutive residuals (an FRF line's real and imaginary
/// parts: one observation), e_g the jackknife-like (HC3 / CR3) leverage correction of the
/// group's residuals, without which lines of high leverage (the few at a sharp resonance) make
/// C too small. It agrees with s^2 A^-1 under constant noise and holds where the noise grows with
/// the signal (multiplicative FRF noise, issue 22 item 2), where s^2 A^-1 does not. Nothing when
/// the Jacobian is not finite or the residual count is not a multiple of group_size.
/// `residuals` (when not null) receives the residuals at which it was evaluated.
std::optional<Eigen::MatrixXd> sandwich_covariance(ceres::Problem& problem,
                                                   const std::vector<double*>& blocks,
                                                   int group_size,
                                                   std::vector<double>* residuals = nullptr);

/// A group whose leverage exceeds this (the observation alone fixes a direction of the fit)
/// keeps its raw residual: (1 - h)^-1 would grow without bound.
inline constexpr double kMaxGroupLeverage = 0.99;

/// The fit-quality numbers of a least-squares fit.
struct QualityNumbers {
  double r_squared = 0.0;     ///< 1 - RSS / SST
  double nrmse = 0.0;         ///< sqrt(RSS / SST)
  double residual_rms = 0.0;  ///< sqrt(RSS / (N - p)), the noise estimate
};

/// From the residual sum of squares `rss`, the total sum of squares `sst` of the data about
/// their mean, and the degrees of freedom N - p. `constant_data` is what R^2 and NRMSE are
/// where SST is not positive.
QualityNumbers quality_numbers(double rss, double sst, double dof, double constant_data);

/// The number of iterations Ceres made (steps accepted and rejected).
int iterations(const ceres::Solver::Summary& summary);

}  // namespace sdofid::detail
