// The joint fit of several FRFs with shared poles (THEORY.md sections 4, 5 and 7).
#include "sdofid/fit/joint_frf_fit.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>

#include "fit/ceres_support.hpp"
#include "fit/frf_support.hpp"

namespace sdofid {
namespace {

using Complex = std::complex<double>;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
// The bounds of zeta, as fit_frf's.
constexpr double kMinDamping = 1e-8;
constexpr double kMaxDamping = 3.0;

// One FRF as the solver sees it: scaled to max |y| = 1, weights 1 / sigma on the same scale.
struct ChannelData {
  std::vector<double> f, weight, xu, xl;
  std::vector<Complex> y;
  double scale = 1.0, f_ref = 1.0;
  FrfModel model = FrfModel::kReceptance;
  bool magnitude = false, real_gain = false, residual = false;
  std::size_t modes = 1;
  // Real parameters per mode's gain, and in the channel's block.
  [[nodiscard]] std::size_t gain_width() const { return magnitude || real_gain ? 1 : 2; }
  [[nodiscard]] std::size_t linear_size() const {
    return modes * gain_width() + (residual && !magnitude ? 4 : 0);
  }
  [[nodiscard]] std::size_t residuals() const { return f.size() * (magnitude ? 1 : 2); }
};

Expected<ChannelData> channel_data(const JointFrfChannel& c, std::size_t modes, double f_ref) {
  const std::size_t n = c.frequency_hz.size();
  if (c.response.size() != n || c.noise_std.size() != n)
    return make_error(ErrorCode::kInvalidArgument,
                      "fit_joint_frf: a channel's frequency, response and noise_std differ in length");
  ChannelData d;
  d.model = c.model;
  d.magnitude = c.magnitude_only;
  d.real_gain = c.real_gain && !d.magnitude;
  d.residual = c.residual_terms && !d.magnitude;
  d.modes = modes;
  d.f_ref = f_ref;
  const int p = numerator_power(c.model);
  double largest = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    const Complex h = c.response[j];
    if (!std::isfinite(c.frequency_hz[j]) || !std::isfinite(h.real()) || !std::isfinite(h.imag()))
      return make_error(ErrorCode::kInvalidArgument, "fit_joint_frf: a value is not finite");
    if (!(c.frequency_hz[j] > 0.0) || !(c.noise_std[j] > 0.0) || !std::isfinite(c.noise_std[j]))
      continue;
    Complex y = d.magnitude ? Complex(std::abs(h.real()), 0.0) : h;
    if (c.conjugate) y = std::conj(y);
    const double x = c.frequency_hz[j] / f_ref;
    d.f.push_back(c.frequency_hz[j]);
    d.y.push_back(y);
    d.weight.push_back(1.0 / c.noise_std[j]);
    d.xu.push_back(std::pow(x, p));
    d.xl.push_back(std::pow(x, p - 2));
    largest = std::max(largest, std::abs(y));
  }
  if (!(largest > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "fit_joint_frf: a channel is zero on every line");
  d.scale = largest;
  for (Complex& y : d.y) y /= largest;
  for (double& w : d.weight) w *= largest;
  return d;
}

// The complex effect of each parameter of the channel's linear block on the model at line j
// (the model is linear in them): per mode h_m (and i h_m for a complex gain), then xu, i xu,
// xl, i xl; magnitude-only fits use the real gains' h_m.
void linear_basis(const ChannelData& d, std::size_t j, const std::vector<detail::ShapeEval>& s,
                  std::vector<Complex>& basis) {
  const Complex i(0.0, 1.0);
  basis.clear();
  for (std::size_t m = 0; m < d.modes; ++m) {
    basis.push_back(s[m].h);
    if (d.gain_width() == 2) basis.push_back(i * s[m].h);
  }
  if (d.residual && !d.magnitude) {
    basis.insert(basis.end(), {Complex(d.xu[j]), i * d.xu[j], Complex(d.xl[j]), i * d.xl[j]});
  }
}

Complex mode_gain(const ChannelData& d, const double* lin, std::size_t m) {
  const std::size_t w = d.gain_width();
  return w == 1 ? Complex(lin[m], 0.0) : Complex(lin[2 * m], lin[2 * m + 1]);
}

std::vector<detail::ShapeEval> shapes_at(const ChannelData& d, const double* theta, double f) {
  std::vector<detail::ShapeEval> s(d.modes);
  for (std::size_t m = 0; m < d.modes; ++m)
    s[m] = detail::shape_with_derivatives(d.model, f / std::exp(theta[2 * m]), std::exp(theta[2 * m + 1]));
  return s;
}

class ChannelCost final : public ceres::CostFunction {
 public:
  explicit ChannelCost(const ChannelData& d) : d_(d) {
    set_num_residuals(static_cast<int>(d_.residuals()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(2 * d_.modes));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(d_.linear_size()));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* theta = parameters[0];
    const double* lin = parameters[1];
    const std::size_t nt = 2 * d_.modes, nl = d_.linear_size();
    std::vector<Complex> basis, dtheta(nt);
    for (std::size_t j = 0; j < d_.f.size(); ++j) {
      const std::vector<detail::ShapeEval> s = shapes_at(d_, theta, d_.f[j]);
      linear_basis(d_, j, s, basis);
      Complex m = 0.0;
      for (std::size_t k = 0; k < nl; ++k) m += lin[k] * basis[k];
      for (std::size_t q = 0; q < d_.modes; ++q) {
        const Complex g = mode_gain(d_, lin, q);
        const double w = d_.f[j] / std::exp(theta[2 * q]);
        dtheta[2 * q] = g * s[q].dh_dw * (-w);
        dtheta[2 * q + 1] = g * s[q].dh_dz * std::exp(theta[2 * q + 1]);
      }
      const double wt = d_.weight[j];
      if (d_.magnitude) {
        const double a = std::abs(m), inv = a > 0.0 ? 1.0 / a : 0.0;
        residuals[j] = wt * (a - d_.y[j].real());
        const auto put = [&](double* jac, std::size_t width, std::size_t col, Complex v) {
          if (jac != nullptr) jac[j * width + col] = wt * (std::conj(m) * v).real() * inv;
        };
        if (jacobians == nullptr) continue;
        for (std::size_t k = 0; k < nt; ++k) put(jacobians[0], nt, k, dtheta[k]);
        for (std::size_t k = 0; k < nl; ++k) put(jacobians[1], nl, k, basis[k]);
        continue;
      }
      const Complex r = wt * (m - d_.y[j]);
      residuals[2 * j] = r.real();
      residuals[2 * j + 1] = r.imag();
      if (jacobians == nullptr) continue;
      const auto put = [&](double* jac, std::size_t width, std::size_t col, Complex v) {
        if (jac == nullptr) return;
        jac[(2 * j) * width + col] = wt * v.real();
        jac[(2 * j + 1) * width + col] = wt * v.imag();
      };
      for (std::size_t k = 0; k < nt; ++k) put(jacobians[0], nt, k, dtheta[k]);
      for (std::size_t k = 0; k < nl; ++k) put(jacobians[1], nl, k, basis[k]);
    }
    return true;
  }

 private:
  const ChannelData& d_;
};

// The channel's linear block at fixed poles by weighted linear least squares (real and
// imaginary parts stacked; magnitude-only channels: |H| against the |h_m|, a start only).
std::vector<double> linear_start(const ChannelData& d, const std::vector<double>& theta) {
  const std::size_t nl = d.linear_size(), rows = d.residuals();
  Eigen::MatrixXd a(rows, nl);
  Eigen::VectorXd b(rows);
  std::vector<Complex> basis;
  for (std::size_t j = 0; j < d.f.size(); ++j) {
    linear_basis(d, j, shapes_at(d, theta.data(), d.f[j]), basis);
    const double wt = d.weight[j];
    for (std::size_t k = 0; k < nl; ++k) {
      if (d.magnitude) {
        a(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(k)) = wt * std::abs(basis[k]);
      } else {
        a(static_cast<Eigen::Index>(2 * j), static_cast<Eigen::Index>(k)) = wt * basis[k].real();
        a(static_cast<Eigen::Index>(2 * j + 1), static_cast<Eigen::Index>(k)) = wt * basis[k].imag();
      }
    }
    if (d.magnitude) {
      b(static_cast<Eigen::Index>(j)) = wt * d.y[j].real();
    } else {
      b(static_cast<Eigen::Index>(2 * j)) = wt * d.y[j].real();
      b(static_cast<Eigen::Index>(2 * j + 1)) = wt * d.y[j].imag();
    }
  }
  const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
  std::vector<double> out(nl, 0.0);
  if (x.allFinite()) {
    for (std::size_t k = 0; k < nl; ++k) out[k] = x(static_cast<Eigen::Index>(k));
  } else {
    out[0] = 1.0;
  }
  return out;
}

Expected<void> check_options(std::span<const JointFrfChannel> channels, const JointFrfFitOptions& o) {
  if (channels.empty()) return make_error(ErrorCode::kInvalidArgument, "fit_joint_frf: no channel");
  if (o.modes.empty()) return make_error(ErrorCode::kInvalidArgument, "fit_joint_frf: no mode");
  for (const ModeGuess& g : o.modes) {
    if (!(g.natural_frequency_hz > 0.0) || !(g.damping_ratio > 0.0) ||
        !std::isfinite(g.natural_frequency_hz) || !std::isfinite(g.damping_ratio))
      return make_error(ErrorCode::kInvalidArgument,
                        "fit_joint_frf: the start values of f_n and zeta must be positive");
  }
  return {};
}

// The problem's data: every channel, the parameter blocks and the lines' frequency range.
// Every parameter block lives in one buffer, the shared poles first, then each channel's linear
// block in channel order: ceres::Covariance orders the blocks by their addresses, so separate
// allocations (whose order the allocator decides) gave covariances that differed from run to
// run in the last digits. A moved Problem keeps the buffer, so the spans stay valid.
struct Problem {
  std::vector<ChannelData> data;
  std::vector<double> storage;
  std::span<double> theta;                ///< log f_n, log zeta per mode
  std::vector<std::span<double>> linear;  ///< each channel's linear block
  double f_min = 0.0, f_max = 0.0;
  std::size_t residuals = 0, parameters = 0;
};

Expected<Problem> problem_data(std::span<const JointFrfChannel> channels, const JointFrfFitOptions& o) {
  Problem p;
  p.f_min = std::numeric_limits<double>::infinity();
  for (const JointFrfChannel& c : channels) {
    auto d = channel_data(c, o.modes.size(), o.modes.front().natural_frequency_hz);
    if (!d) return std::unexpected(d.error());
    p.f_min = std::min(p.f_min, d->f.front());
    p.f_max = std::max(p.f_max, d->f.back());
    p.residuals += d->residuals();
    p.parameters += d->linear_size();
    p.data.push_back(std::move(*d));
  }
  p.parameters += 2 * o.modes.size();
  if (p.residuals < p.parameters + 1)
    return make_error(ErrorCode::kInvalidArgument,
                      "fit_joint_frf: " + std::to_string(p.residuals) + " residuals are too few for " +
                          std::to_string(p.parameters) + " parameters");
  std::vector<double> theta;
  for (const ModeGuess& g : o.modes) {
    theta.push_back(std::log(std::clamp(g.natural_frequency_hz, 0.5 * p.f_min * 1.0001, 2.0 * p.f_max / 1.0001)));
    theta.push_back(std::log(std::clamp(g.damping_ratio, kMinDamping * 1.0001, kMaxDamping / 1.0001)));
  }
  p.storage = theta;
  std::vector<std::size_t> at;
  for (const ChannelData& d : p.data) {
    at.push_back(p.storage.size());
    const std::vector<double> lin = linear_start(d, theta);
    p.storage.insert(p.storage.end(), lin.begin(), lin.end());
  }
  p.theta = std::span<double>(p.storage).first(theta.size());
  for (std::size_t k = 0; k < p.data.size(); ++k)
    p.linear.push_back(std::span<double>(p.storage).subspan(at[k], p.data[k].linear_size()));
  return p;
}

// Does the noise grow with |H| in any channel (the Breusch-Pagan test on its part of the
// residuals, groups of `gs`)?
bool any_noise_grows(const Problem& p, const std::vector<double>& res, std::size_t gs) {
  std::size_t at = 0;
  for (const ChannelData& d : p.data) {
    const std::size_t n = d.residuals();
    if (at + n > res.size()) return false;
    if ((gs == 2 || d.magnitude) &&
        detail::noise_grows_with_magnitude(d.y, std::span<const double>(res).subspan(at, n), gs))
      return true;
    at += n;
  }
  return false;
}

// Where the noise grows with |H| (or the sandwich's std exceeds kSandwichRatio times the
// classical one), the standard errors of f_n and zeta are the larger of s^2 (J^T J)^-1's and
// the sandwich's (one group per line: 2 residuals; 1 with any magnitude-only FRF), fit_frf's rule.
void widen_by_sandwich(Problem& p, ceres::Problem& problem, JointFrfFitResult& r) {
  std::vector<double*> blocks = {p.theta.data()};
  bool any_magnitude = false;
  for (std::size_t k = 0; k < p.data.size(); ++k) {
    blocks.push_back(p.linear[k].data());
    any_magnitude = any_magnitude || p.data[k].magnitude;
  }
  const std::size_t gs = any_magnitude ? 1 : 2;
  std::vector<double> res;
  const auto sc = detail::sandwich_covariance(problem, blocks, static_cast<int>(gs), &res);
  if (!sc) return;
  std::vector<double> fn_std(r.modes.size()), z_std(r.modes.size());
  bool far_apart = false;
  for (std::size_t m = 0; m < r.modes.size(); ++m) {
    const auto i = static_cast<Eigen::Index>(2 * m);
    if (!((*sc)(i, i) >= 0.0) || !((*sc)(i + 1, i + 1) >= 0.0)) return;
    fn_std[m] = r.modes[m].natural_frequency_hz * std::sqrt((*sc)(i, i));
    z_std[m] = r.modes[m].damping_ratio * std::sqrt((*sc)(i + 1, i + 1));
    far_apart = far_apart || fn_std[m] > detail::kSandwichRatio * r.modes[m].natural_frequency_hz_std ||
                z_std[m] > detail::kSandwichRatio * r.modes[m].damping_ratio_std;
  }
  if (!far_apart && !any_noise_grows(p, res, gs)) return;
  r.heteroscedastic = true;
  for (std::size_t m = 0; m < r.modes.size(); ++m) {
    r.modes[m].natural_frequency_hz_std = std::max(r.modes[m].natural_frequency_hz_std, fn_std[m]);
    r.modes[m].damping_ratio_std = std::max(r.modes[m].damping_ratio_std, z_std[m]);
  }
}

// The standard errors of the shared poles: s^2 (J^T J)^-1 through detail::compute_covariance,
// s^2 = 2 cost / (N - P), then widen_by_sandwich (fit_frf's rules).
void standard_errors(Problem& p, ceres::Problem& problem, const ceres::Solver::Summary& summary,
                     JointFrfFitResult& r) {
  const std::size_t nt = p.theta.size();
  const double s2 = 2.0 * summary.final_cost / static_cast<double>(p.residuals - p.parameters);
  ceres::Covariance covariance(detail::covariance_options(-1));
  const std::vector<std::pair<const double*, const double*>> pairs = {{p.theta.data(), p.theta.data()}};
  if (!detail::compute_covariance(covariance, pairs, problem, summary)) return;
  std::vector<double> c(nt * nt);
  covariance.GetCovarianceBlock(p.theta.data(), p.theta.data(), c.data());
  for (std::size_t k = 0; k < nt; ++k)
    if (!std::isfinite(c[k * nt + k]) || c[k * nt + k] < 0.0) return;
  r.covariance_ok = true;
  for (std::size_t m = 0; m < r.modes.size(); ++m) {
    r.modes[m].natural_frequency_hz_std = r.modes[m].natural_frequency_hz * std::sqrt(c[2 * m * nt + 2 * m] * s2);
    r.modes[m].damping_ratio_std = r.modes[m].damping_ratio * std::sqrt(c[(2 * m + 1) * nt + 2 * m + 1] * s2);
  }
  r.correlation_fn_zeta = c[0] > 0.0 && c[nt + 1] > 0.0 ? c[1] / std::sqrt(c[0] * c[nt + 1]) : kNan;
  widen_by_sandwich(p, problem, r);
}

// Each channel's residues (in its own units) and its weighted chi^2 per degree of freedom.
void channel_fits(const Problem& p, JointFrfFitResult& r) {
  for (std::size_t k = 0; k < p.data.size(); ++k) {
    const ChannelData& d = p.data[k];
    const std::span<const double> lin = p.linear[k];
    JointFrfChannelFit c;
    for (std::size_t m = 0; m < d.modes; ++m) c.gain.push_back(mode_gain(d, lin.data(), m) * d.scale);
    if (d.residual && !d.magnitude) {
      const std::size_t o = d.modes * d.gain_width();
      c.upper_residual = Complex(lin[o], lin[o + 1]) * d.scale;
      c.lower_residual = Complex(lin[o + 2], lin[o + 3]) * d.scale;
    }
    c.reference_frequency_hz = d.f_ref;
    c.lines = d.f.size();
    std::vector<double> res(d.residuals());
    const double* params[2] = {p.theta.data(), lin.data()};
    ChannelCost cost(d);
    if (cost.Evaluate(params, res.data(), nullptr) && res.size() > d.linear_size()) {
      double ss = 0.0;
      for (double v : res) ss += v * v;
      c.chi2_per_dof = ss / static_cast<double>(res.size() - d.linear_size());
    }
    r.channels.push_back(std::move(c));
  }
}

}  // namespace

Expected<JointFrfFitResult> fit_joint_frf(std::span<const JointFrfChannel> channels,
                                          const JointFrfFitOptions& options) {
  if (auto ok = check_options(channels, options); !ok) return std::unexpected(ok.error());
  auto prepared = problem_data(channels, options);
  if (!prepared) return std::unexpected(prepared.error());
  Problem& p = *prepared;
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (std::size_t k = 0; k < p.data.size(); ++k)
    problem.AddResidualBlock(new ChannelCost(p.data[k]), nullptr, p.theta.data(), p.linear[k].data());
  for (std::size_t m = 0; m < options.modes.size(); ++m) {
    problem.SetParameterLowerBound(p.theta.data(), static_cast<int>(2 * m), std::log(0.5 * p.f_min));
    problem.SetParameterUpperBound(p.theta.data(), static_cast<int>(2 * m), std::log(2.0 * p.f_max));
    problem.SetParameterLowerBound(p.theta.data(), static_cast<int>(2 * m + 1), std::log(kMinDamping));
    problem.SetParameterUpperBound(p.theta.data(), static_cast<int>(2 * m + 1), std::log(kMaxDamping));
  }
  detail::SolverSettings settings;  // the FRF fit's: DENSE_QR, tolerances 1e-15 / 1e-14 / 1e-20
  settings.max_iterations = std::max(1, options.max_iterations);
  const ceres::Solver::Summary summary = detail::solve(problem, settings);

  JointFrfFitResult r;
  for (std::size_t m = 0; m < options.modes.size(); ++m) {
    ModeFit f;
    f.natural_frequency_hz = std::exp(p.theta[2 * m]);
    f.damping_ratio = std::exp(p.theta[2 * m + 1]);
    f.natural_frequency_hz_std = f.damping_ratio_std = kNan;
    r.modes.push_back(f);
  }
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.termination = summary.message;
  r.iterations = detail::iterations(summary);
  r.residuals = p.residuals;
  r.parameters = p.parameters;
  r.weighted_cost = summary.final_cost;
  r.chi2_per_dof = 2.0 * summary.final_cost / static_cast<double>(p.residuals - p.parameters);
  standard_errors(p, problem, summary, r);
  channel_fits(p, r);
  return r;
}

}  // namespace sdofid
