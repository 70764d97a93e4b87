// Private: what every Ceres fit of the library shares around the solver (THEORY.md section 7:
// the covariance of a least-squares estimate is (J^T J)^-1 at the optimum, scaled by the noise).
#pragma once

#include <ceres/ceres.h>

#include <utility>
#include <vector>

namespace sdofid::detail {

/// ceres::Solve, with the solver's logging silenced first (quiet_solver_logging): every Ceres
/// fit of the library solves through here.
void solve(const ceres::Solver::Options& options, ceres::Problem& problem,
           ceres::Solver::Summary& summary);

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

/// ceres::Covariance::Compute on `blocks`, only where covariance_is_computable holds; false
/// (nothing computed) otherwise, as for a covariance Ceres could not compute.
bool compute_covariance(ceres::Covariance& covariance,
                        const std::vector<std::pair<const double*, const double*>>& blocks,
                        ceres::Problem& problem, const ceres::Solver::Summary& summary);

}  // namespace sdofid::detail
