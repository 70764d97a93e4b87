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

ceres::Solver::Options solver_options(const SolverSettings& settings) {
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = settings.linear_solver;
  so.max_num_iterations = settings.max_iterations;
  if (settings.max_line_search_iterations >= 0) {
    so.max_num_line_search_step_size_iterations = settings.max_line_search_iterations;
  }
  so.function_tolerance = settings.function_tolerance;
  so.parameter_tolerance = settings.parameter_tolerance;
  so.gradient_tolerance = settings.gradient_tolerance;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  return so;
}

ceres::Solver::Summary solve(ceres::Problem& problem, const SolverSettings& settings) {
  quiet_solver_logging();
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(settings), &problem, &summary);
  return summary;
}

namespace {

bool evaluates_finite(ceres::Problem& problem) {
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

}  // namespace

bool covariance_is_computable(ceres::Problem& problem, const ceres::Solver::Summary& summary) {
  return summary.termination_type != ceres::FAILURE && evaluates_finite(problem);
}

ceres::Covariance::Options covariance_options(int null_space_rank) {
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = null_space_rank;
  co.min_reciprocal_condition_number = 1e-14;  // Ceres' default, written out
  co.num_threads = 1;
  return co;
}

bool compute_covariance(ceres::Covariance& covariance,
                        const std::vector<std::pair<const double*, const double*>>& blocks,
                        ceres::Problem& problem, const ceres::Solver::Summary& summary) {
  quiet_solver_logging();  // no "near singular" line on stderr
  return covariance_is_computable(problem, summary) && covariance.Compute(blocks, &problem);
}

bool compute_covariance(ceres::Covariance& covariance,
                        const std::vector<std::pair<const double*, const double*>>& blocks,
                        ceres::Problem& problem) {
  quiet_solver_logging();  // no "near singular" line on stderr
  return evaluates_finite(problem) && covariance.Compute(blocks, &problem);
}

QualityNumbers quality_numbers(double rss, double sst, double dof, double constant_data) {
  QualityNumbers q;
  q.r_squared = sst > 0.0 ? 1.0 - rss / sst : constant_data;
  q.nrmse = sst > 0.0 ? std::sqrt(rss / sst) : constant_data;
  q.residual_rms = std::sqrt(rss / dof);
  return q;
}

int iterations(const ceres::Solver::Summary& summary) {
  return summary.num_successful_steps + summary.num_unsuccessful_steps;
}

}  // namespace sdofid::detail
