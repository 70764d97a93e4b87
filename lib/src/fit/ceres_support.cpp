#include "fit/ceres_support.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <mutex>

namespace sdofid::detail {

void quiet_solver_logging() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (!google::IsGoogleLoggingInitialized()) FLAGS_minloglevel = google::GLOG_FATAL;
  });
}

void solve(const ceres::Solver::Options& options, ceres::Problem& problem,
           ceres::Solver::Summary& summary) {
  quiet_solver_logging();
  ceres::Solve(options, &problem, &summary);
}

bool covariance_is_computable(ceres::Problem& problem, const ceres::Solver::Summary& summary) {
  if (summary.termination_type == ceres::FAILURE) return false;
  double cost = 0.0;
  std::vector<double> residuals;
  ceres::CRSMatrix jacobian;
  if (!problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, &residuals, nullptr,
                        &jacobian)) {
    return false;
  }
  const auto finite = [](double v) { return std::isfinite(v); };
  return std::isfinite(cost) && std::all_of(residuals.begin(), residuals.end(), finite) &&
         std::all_of(jacobian.values.begin(), jacobian.values.end(), finite);
}

bool compute_covariance(ceres::Covariance& covariance,
                        const std::vector<std::pair<const double*, const double*>>& blocks,
                        ceres::Problem& problem, const ceres::Solver::Summary& summary) {
  quiet_solver_logging();
  return covariance_is_computable(problem, summary) && covariance.Compute(blocks, &problem);
}

}  // namespace sdofid::detail
