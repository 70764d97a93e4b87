// fit_joint_decay: several channels, one set of modes (issue 21, item 3; THEORY.md sections 2, 7).
#include "sdofid/fit/joint_decay_fit.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "fit/ceres_support.hpp"
#include "sdofid/model/oscillator.hpp"

namespace sdofid {
namespace {

constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

// One channel's samples (strided) and the layout of its linear block: [a_m, b_m]..., c0, (c1).
struct ChannelData {
  std::vector<double> tau, x;
  double weight = 1.0;  // 1 / sigma_c
  bool drift = false;
  [[nodiscard]] int linear_size(int modes) const { return 2 * modes + 1 + (drift ? 1 : 0); }
};

class ChannelCost final : public ceres::CostFunction {
 public:
  ChannelCost(const ChannelData& d, int modes) : d_(d), modes_(modes) {
    set_num_residuals(static_cast<int>(d.x.size()));
    mutable_parameter_block_sizes()->push_back(2 * modes);
    mutable_parameter_block_sizes()->push_back(d.linear_size(modes));
  }

  bool Evaluate(double const* const* p, double* residuals, double** jac) const override {
    const double* shared = p[0];
    const double* lin = p[1];
    const int nl = d_.linear_size(modes_);
    std::vector<double> wn(static_cast<std::size_t>(modes_)), zeta(wn.size());
    for (int m = 0; m < modes_; ++m) {
      wn[static_cast<std::size_t>(m)] = std::exp(shared[2 * m]);
      zeta[static_cast<std::size_t>(m)] = std::exp(shared[2 * m + 1]);
    }
    for (std::size_t i = 0; i < d_.x.size(); ++i) {
      const double t = d_.tau[i];
      double model = lin[2 * modes_] + (d_.drift ? lin[2 * modes_ + 1] * t : 0.0);
      for (int m = 0; m < modes_; ++m) {
        const auto k = static_cast<std::size_t>(m);
        const FreeBasis b = free_basis(t, wn[k], zeta[k]);
        const double a = lin[2 * m], c = lin[2 * m + 1];
        model += a * b.ec + c * b.es;
        if (jac != nullptr && jac[0] != nullptr) {
          jac[0][i * 2 * modes_ + 2 * m] = d_.weight * wn[k] * (a * b.dec_dwn + c * b.des_dwn);
          jac[0][i * 2 * modes_ + 2 * m + 1] =
              d_.weight * zeta[k] * (a * b.dec_dzeta + c * b.des_dzeta);
        }
        if (jac != nullptr && jac[1] != nullptr) {
          jac[1][i * nl + 2 * m] = d_.weight * b.ec;
          jac[1][i * nl + 2 * m + 1] = d_.weight * b.es;
        }
      }
      if (jac != nullptr && jac[1] != nullptr) {
        jac[1][i * nl + 2 * modes_] = d_.weight;
        if (d_.drift) jac[1][i * nl + 2 * modes_ + 1] = d_.weight * t;
      }
      residuals[i] = d_.weight * (model - d_.x[i]);
      if (!std::isfinite(residuals[i])) return false;
    }
    return true;
  }

 private:
  const ChannelData& d_;
  int modes_;
};

// The linear block of one channel by least squares at the shared modes; returns the residual
// sum of squares (unweighted).
double solve_linear(const ChannelData& d, const std::vector<double>& shared, int modes,
                    std::vector<double>& lin) {
  const int nl = d.linear_size(modes);
  const auto n = static_cast<Eigen::Index>(d.x.size());
  Eigen::MatrixXd a(n, nl);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = d.tau[static_cast<std::size_t>(i)];
    for (int m = 0; m < modes; ++m) {
      const FreeBasis b = free_basis(t, std::exp(shared[static_cast<std::size_t>(2 * m)]),
                                     std::exp(shared[static_cast<std::size_t>(2 * m + 1)]));
      a(i, 2 * m) = b.ec;
      a(i, 2 * m + 1) = b.es;
    }
    a(i, 2 * modes) = 1.0;
    if (d.drift) a(i, 2 * modes + 1) = t;
  }
  const Eigen::Map<const Eigen::VectorXd> x(d.x.data(), n);
  // Equilibrated columns (ES has units of time).
  Eigen::VectorXd s = a.colwise().norm().transpose();
  for (Eigen::Index k = 0; k < s.size(); ++k) {
    if (!(s[k] > 0.0)) s[k] = 1.0;
  }
  const Eigen::MatrixXd as = a * s.cwiseInverse().asDiagonal();
  const Eigen::VectorXd c = s.cwiseInverse().asDiagonal() * as.colPivHouseholderQr().solve(x);
  lin.assign(c.data(), c.data() + c.size());
  return (a * c - x).squaredNorm();
}

ChannelData channel_data(const JointDecayChannel& c, double f_max, std::size_t max_samples) {
  ChannelData d;
  const std::size_t n = c.x.size();
  std::size_t stride = (n + max_samples - 1) / std::max<std::size_t>(max_samples, 1);
  if (n > 1 && f_max > 0.0) {
    const double fs = static_cast<double>(n - 1) / (c.time_s[n - 1] - c.time_s[0]);
    stride = std::min(stride, static_cast<std::size_t>(std::max(1.0, std::floor(fs / (4.0 * f_max)))));
  }
  stride = std::max<std::size_t>(stride, 1);
  for (std::size_t i = 0; i < n; i += stride) {
    d.tau.push_back(c.time_s[i] - c.time_s[0]);
    d.x.push_back(c.x[i]);
  }
  d.weight = 1.0 / c.noise_std;
  d.drift = c.fit_drift;
  return d;
}

struct Solved {
  ceres::Solver::Summary summary;
  double chi2 = 0.0;
};

Solved solve(std::vector<ChannelData>& data, std::vector<double>& shared,
             std::vector<std::vector<double>>& lin, int modes, int max_iterations,
             ceres::Problem& problem) {
  for (std::size_t c = 0; c < data.size(); ++c) {
    problem.AddResidualBlock(new ChannelCost(data[c], modes), nullptr, shared.data(), lin[c].data());
  }
  for (int m = 0; m < modes; ++m) {
    // As fit_free_decay: each mode within two decades of its start, zeta in [1e-8, 1e3].
    const double ln_w = shared[static_cast<std::size_t>(2 * m)];
    problem.SetParameterLowerBound(shared.data(), 2 * m, ln_w - std::log(100.0));
    problem.SetParameterUpperBound(shared.data(), 2 * m, ln_w + std::log(100.0));
    problem.SetParameterLowerBound(shared.data(), 2 * m + 1, std::log(1e-8));
    problem.SetParameterUpperBound(shared.data(), 2 * m + 1, std::log(1e3));
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = max_iterations;
  so.function_tolerance = 1e-15;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-14;
  so.max_num_line_search_step_size_iterations = 0;
  so.logging_type = ceres::SILENT;
  Solved s;
  ceres::Solve(so, &problem, &s.summary);
  s.chi2 = 2.0 * s.summary.final_cost;
  return s;
}

}  // namespace

Expected<JointDecayFitResult> fit_joint_decay(std::span<const JointDecayChannel> channels,
                                              const JointDecayFitOptions& o) {
  if (channels.empty() || o.modes.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "the joint fit needs a channel and a mode");
  }
  double f_max = 0.0;
  for (const auto& g : o.modes) {
    if (!(g.natural_frequency_hz > 0.0) || !(g.damping_ratio > 0.0) ||
        !std::isfinite(g.natural_frequency_hz) || !std::isfinite(g.damping_ratio)) {
      return make_error(ErrorCode::kInvalidArgument, "the joint fit needs positive start modes");
    }
    f_max = std::max(f_max, g.natural_frequency_hz);
  }
  const int modes = static_cast<int>(o.modes.size());
  std::vector<ChannelData> data;
  for (const auto& c : channels) {
    if (c.time_s.size() != c.x.size() || !(c.noise_std > 0.0) || !std::isfinite(c.noise_std)) {
      return make_error(ErrorCode::kInvalidArgument,
                        "a joint-fit channel has mismatched spans or no positive noise level");
    }
    data.push_back(channel_data(c, f_max, o.max_samples_per_channel));
    if (data.back().x.size() < static_cast<std::size_t>(data.back().linear_size(modes) + 4)) {
      return make_error(ErrorCode::kNotIdentifiable, "too few samples in a channel of the joint fit");
    }
  }
  std::vector<double> shared;
  for (const auto& g : o.modes) {
    shared.push_back(std::log(kTwoPi * g.natural_frequency_hz));
    shared.push_back(std::log(g.damping_ratio));
  }
  std::vector<std::vector<double>> lin(data.size());
  for (std::size_t c = 0; c < data.size(); ++c) solve_linear(data[c], shared, modes, lin[c]);

  JointDecayFitResult r;
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  auto problem = std::make_unique<ceres::Problem>(po);
  Solved s = solve(data, shared, lin, modes, o.max_iterations, *problem);
  if (o.reweight) {
    // sigma_c from the channel's residual under the joint model (its maximum-likelihood noise
    // level, the model's own), then the fit again from there.
    for (std::size_t c = 0; c < data.size(); ++c) {
      const double rss = solve_linear(data[c], shared, modes, lin[c]);
      const double dof = static_cast<double>(data[c].x.size()) - data[c].linear_size(modes);
      if (rss > 0.0 && dof > 0.0) data[c].weight = 1.0 / std::sqrt(rss / dof);
    }
    problem = std::make_unique<ceres::Problem>(po);
    s = solve(data, shared, lin, modes, o.max_iterations, *problem);
  }
  r.converged = s.summary.termination_type == ceres::CONVERGENCE;
  r.termination = s.summary.message;
  r.iterations = static_cast<int>(s.summary.iterations.size()) - 1;
  for (const auto& d : data) {
    r.residuals += d.x.size();
    r.parameters += static_cast<std::size_t>(d.linear_size(modes));
  }
  r.parameters += static_cast<std::size_t>(2 * modes);
  const double dof = static_cast<double>(r.residuals) - static_cast<double>(r.parameters);
  r.chi2_per_dof = dof > 0.0 ? s.chi2 / dof : kNoValue;

  std::vector<double> cov(static_cast<std::size_t>(4 * modes * modes), kNoValue);
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = -1;
  ceres::Covariance covariance(co);
  const std::vector<std::pair<const double*, const double*>> blocks{{shared.data(), shared.data()}};
  if (detail::compute_covariance(covariance, blocks, *problem, s.summary)) {
    r.covariance_ok = covariance.GetCovarianceBlock(shared.data(), shared.data(), cov.data());
  }
  const auto np = static_cast<std::size_t>(2 * modes);
  const double s2 = std::isfinite(r.chi2_per_dof) ? r.chi2_per_dof : kNoValue;
  for (int m = 0; m < modes; ++m) {
    const auto k = static_cast<std::size_t>(2 * m);
    ModeFit f;
    const double wn = std::exp(shared[k]), z = std::exp(shared[k + 1]);
    f.natural_frequency_hz = wn / kTwoPi;
    f.damping_ratio = z;
    const double vf = cov[k * np + k] * s2, vz = cov[(k + 1) * np + k + 1] * s2;
    f.natural_frequency_hz_std = r.covariance_ok && vf >= 0.0 ? f.natural_frequency_hz * std::sqrt(vf) : kNoValue;
    f.damping_ratio_std = r.covariance_ok && vz >= 0.0 ? z * std::sqrt(vz) : kNoValue;
    r.modes.push_back(f);
  }
  if (r.covariance_ok && cov[0] > 0.0 && cov[np + 1] > 0.0) {
    r.correlation_fn_zeta = cov[1] / std::sqrt(cov[0] * cov[np + 1]);
  }
  for (std::size_t c = 0; c < data.size(); ++c) {
    JointChannelFit cf;
    const std::vector<double>& l = lin[c];
    for (int m = 0; m < modes; ++m) {
      const ModeFit& f = r.modes[static_cast<std::size_t>(m)];
      const double wn = kTwoPi * f.natural_frequency_hz;
      const double wd = wn * std::sqrt(std::max(1e-12, 1.0 - f.damping_ratio * f.damping_ratio));
      const double a = l[static_cast<std::size_t>(2 * m)], b = l[static_cast<std::size_t>(2 * m + 1)];
      cf.amplitude.push_back(std::hypot(a, b / wd));
      cf.phase_rad.push_back(std::atan2(-b / wd, a));
    }
    cf.offset = l[static_cast<std::size_t>(2 * modes)];
    if (data[c].drift) cf.drift_per_s = l[static_cast<std::size_t>(2 * modes + 1)];
    cf.noise_std = 1.0 / data[c].weight;
    cf.samples = data[c].x.size();
    std::vector<double> tmp;
    const double rss = solve_linear(data[c], shared, modes, tmp);
    cf.residual_rms = std::sqrt(rss / std::max(1.0, static_cast<double>(cf.samples) - data[c].linear_size(modes)));
    r.channels.push_back(std::move(cf));
  }
  return r;
}

}  // namespace sdofid
