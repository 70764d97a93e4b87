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

namespace {

// The Jacobian of the problem's residuals with respect to `blocks`, dense; nothing when a value
// is not finite.
std::optional<Eigen::MatrixXd> dense_jacobian(ceres::Problem& problem,
                                              const std::vector<double*>& blocks,
                                              std::vector<double>& residuals) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  double cost = 0.0;
  ceres::CRSMatrix jc;
  if (!problem.Evaluate(eo, &cost, &residuals, nullptr, &jc)) return std::nullopt;
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(jc.num_rows, jc.num_cols);
  for (int i = 0; i < jc.num_rows; ++i)
    for (int k = jc.rows[i]; k < jc.rows[i + 1]; ++k) j(i, jc.cols[k]) = jc.values[k];
  const auto finite = [](double v) { return std::isfinite(v); };
  if (!j.allFinite() || !std::all_of(residuals.begin(), residuals.end(), finite))
    return std::nullopt;
  return j;
}

}  // namespace

std::optional<Eigen::MatrixXd> sandwich_covariance(ceres::Problem& problem,
                                                   const std::vector<double*>& blocks,
                                                   int group_size,
                                                   std::vector<double>* residuals) {
  std::vector<double> r;
  const std::optional<Eigen::MatrixXd> jac = dense_jacobian(problem, blocks, r);
  if (residuals != nullptr) *residuals = r;
  if (!jac || group_size < 1 || jac->rows() % group_size != 0) return std::nullopt;
  const Eigen::MatrixXd& j = *jac;
  const Eigen::MatrixXd a_inv =
      Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(j.transpose() * j).pseudoInverse();
  Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(j.cols(), j.cols());
  const Eigen::Index gs = group_size;
  for (Eigen::Index g = 0; g < j.rows(); g += gs) {
    const Eigen::MatrixXd jg = j.middleRows(g, gs);
    const Eigen::Map<const Eigen::VectorXd> rg(r.data() + g, gs);
    const Eigen::MatrixXd h = jg * a_inv * jg.transpose();
    Eigen::VectorXd e = rg;
    if (h.diagonal().maxCoeff() < kMaxGroupLeverage)
      e = (Eigen::MatrixXd::Identity(gs, gs) - h).partialPivLu().solve(rg);
    const Eigen::VectorXd v = jg.transpose() * e;
    meat += v * v.transpose();
  }
  return a_inv * meat * a_inv;
}

}  // namespace sdofid::detail
