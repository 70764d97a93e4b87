#include "fit/ceres_support.hpp"

#include <algorithm>
#include <cmath>

namespace sdofid::detail {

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
  return covariance_is_computable(problem, summary) && covariance.Compute(blocks, &problem);
}

}  // namespace sdofid::detail
