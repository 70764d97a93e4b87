// fit_output_spectrum: the Whittle likelihood of an oscillator's output spectrum (psd_fit.hpp).
#include "sdofid/fit/psd_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <limits>
#include <memory>

#include "fit/ceres_support.hpp"

namespace sdofid {
namespace {

// Below this |u - 1| the deviance ratio g(u) = (u - 1 - ln u) / (u - 1)^2 is taken from its
// Taylor series (to (u - 1)^4: error under 1e-11), where the direct form loses digits.
constexpr double kSeriesBelow = 1e-2;

bool usable_line(double f, double p) { return p > 0.0 && std::isfinite(p) && f > 0.0; }

double deviance_ratio(double u) {
  const double e = u - 1.0;
  if (std::abs(e) < kSeriesBelow) {
    return 0.5 + e * (-1.0 / 3.0 + e * (0.25 + e * (-0.2 + e / 6.0)));
  }
  return (e - std::log1p(e)) / (e * e);
}

// ln S and its gradient in (ln f_n, ln zeta, ln A, ln N0) at frequency f.
struct LogSpectrum {
  double s = 0.0;
  std::array<double, 4> grad{};
};

LogSpectrum log_spectrum(double f, double fn, double zeta, double a, double n0, int p) {
  const double r = f / fn, r2 = r * r;
  const double d = (1.0 - r2) * (1.0 - r2) + 4.0 * zeta * zeta * r2;
  const double b = 4.0 * zeta * zeta * std::pow(r2, p) / d;
  LogSpectrum l;
  l.s = a * b + n0;
  const double share = a * b / l.s;
  l.grad[0] = share * (-2.0 * p + (-4.0 * r2 * (1.0 - r2) + 8.0 * zeta * zeta * r2) / d);
  l.grad[1] = share * (2.0 - 8.0 * zeta * zeta * r2 / d);
  l.grad[2] = share;
  l.grad[3] = n0 / l.s;
  return l;
}

// One line's deviance residual sign(u - 1) sqrt(nu (u - 1 - ln u)) = (u - 1) sqrt(nu g(u)),
// u = P / S, with d r / d theta = -sqrt(nu) / (2 sqrt(g)) d ln S / d theta.
class LineDeviance final : public ceres::SizedCostFunction<1, 1, 1, 1, 1> {
 public:
  LineDeviance(double f, double p, double nu, int power) : f_(f), p_(p), nu_(nu), power_(power) {}
  bool Evaluate(double const* const* x, double* residual, double** jacobians) const override {
    const LogSpectrum l = log_spectrum(f_, std::exp(x[0][0]), std::exp(x[1][0]),
                                       std::exp(x[2][0]), std::exp(x[3][0]), power_);
    if (!(l.s > 0.0) || !std::isfinite(l.s)) return false;
    const double u = p_ / l.s;
    const double g = deviance_ratio(u);
    if (!(u > 0.0) || !std::isfinite(g)) return false;
    residual[0] = (u - 1.0) * std::sqrt(nu_ * g);
    if (jacobians != nullptr) {
      const double scale = -std::sqrt(nu_) / (2.0 * std::sqrt(g));
      for (int i = 0; i < 4; ++i) {
        if (jacobians[i] != nullptr) jacobians[i][0] = scale * l.grad[static_cast<std::size_t>(i)];
      }
    }
    return true;
  }

 private:
  double f_, p_, nu_;
  int power_;
};

// A line's row of the square root of the Fisher information, sqrt(nu / 2) grad ln S: the
// covariance Ceres computes from these rows is the inverse Fisher information.
class LineInformation final : public ceres::SizedCostFunction<1, 1, 1, 1, 1> {
 public:
  LineInformation(double f, double nu, int power) : f_(f), nu_(nu), power_(power) {}
  bool Evaluate(double const* const* x, double* residual, double** jacobians) const override {
    const LogSpectrum l = log_spectrum(f_, std::exp(x[0][0]), std::exp(x[1][0]),
                                       std::exp(x[2][0]), std::exp(x[3][0]), power_);
    if (!(l.s > 0.0) || !std::isfinite(l.s)) return false;
    residual[0] = 0.0;
    if (jacobians != nullptr) {
      const double scale = std::sqrt(nu_ / 2.0);
      for (int i = 0; i < 4; ++i) {
        if (jacobians[i] != nullptr) jacobians[i][0] = scale * l.grad[static_cast<std::size_t>(i)];
      }
    }
    return true;
  }

 private:
  double f_, nu_;
  int power_;
};

struct Params {
  double ln_fn, ln_zeta, ln_a, ln_n0;
};

// Inverse Fisher information at `q`: fills the std and correlation of f_n and zeta.
bool whittle_covariance(std::span<const double> f, std::span<const double> psd, Params q,
                        const PsdFitOptions& o, bool floor_fixed, PsdFitResult& r) {
  ceres::Problem problem;
  for (std::size_t k = 0; k < f.size(); ++k) {
    if (!usable_line(f[k], psd[k])) continue;
    problem.AddResidualBlock(new LineInformation(f[k], o.dof, o.numerator_power), nullptr,
                             &q.ln_fn, &q.ln_zeta, &q.ln_a, &q.ln_n0);
  }
  if (floor_fixed) problem.SetParameterBlockConstant(&q.ln_n0);
  ceres::Solver::Summary none;  // no solve: the covariance at the given parameters
  none.termination_type = ceres::CONVERGENCE;
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance cov(co);
  const std::vector<std::pair<const double*, const double*>> blocks = {
      {&q.ln_fn, &q.ln_fn}, {&q.ln_zeta, &q.ln_zeta}, {&q.ln_fn, &q.ln_zeta}};
  if (!detail::compute_covariance(cov, blocks, problem, none)) return false;
  double vff = 0.0, vzz = 0.0, vfz = 0.0;
  cov.GetCovarianceBlock(&q.ln_fn, &q.ln_fn, &vff);
  cov.GetCovarianceBlock(&q.ln_zeta, &q.ln_zeta, &vzz);
  cov.GetCovarianceBlock(&q.ln_fn, &q.ln_zeta, &vfz);
  const double inflate = std::max(1.0, o.line_correlation_factor);
  if (!(vff >= 0.0) || !(vzz >= 0.0)) return false;
  r.natural_frequency_hz_std = r.natural_frequency_hz * std::sqrt(vff * inflate);
  r.damping_ratio_std = r.damping_ratio * std::sqrt(vzz * inflate);
  r.correlation_fn_zeta = vff > 0.0 && vzz > 0.0 ? vfz / std::sqrt(vff * vzz) : 0.0;
  return true;
}

Expected<void> check_options(std::span<const double> f, std::span<const double> psd,
                             const PsdFitOptions& o) {
  if (f.size() != psd.size()) {
    return make_error(ErrorCode::kInvalidArgument, "frequencies and PSD differ in length");
  }
  const bool positive = o.natural_frequency_hz > 0.0 && o.damping_ratio > 0.0 &&
                        o.peak_level > 0.0 && o.noise_floor > 0.0 && o.dof > 0.0;
  if (!positive || o.numerator_power < 0 || o.numerator_power > 2) {
    return make_error(ErrorCode::kInvalidArgument, "PSD fit: start values must be positive");
  }
  return {};
}

// (nu / 2) sum (N0 / S_k)^2: the Fisher information of ln N0 alone.
double floor_information(std::span<const double> f, std::span<const double> psd,
                         const PsdFitResult& r, const PsdFitOptions& o) {
  double info = 0.0;
  for (std::size_t k = 0; k < psd.size(); ++k) {
    if (!usable_line(f[k], psd[k])) continue;
    const LogSpectrum l = log_spectrum(f[k], r.natural_frequency_hz, r.damping_ratio,
                                       r.peak_level, r.noise_floor, o.numerator_power);
    info += 0.5 * o.dof * l.grad[3] * l.grad[3];
  }
  return info;
}

}  // namespace

double output_spectrum(double frequency_hz, double natural_frequency_hz, double damping_ratio,
                       double peak_level, double noise_floor, int numerator_power) {
  return log_spectrum(frequency_hz, natural_frequency_hz, damping_ratio, peak_level, noise_floor,
                      numerator_power)
      .s;
}

Expected<PsdFitResult> fit_output_spectrum(std::span<const double> frequency_hz,
                                           std::span<const double> psd,
                                           const PsdFitOptions& o) {
  if (auto bad = check_options(frequency_hz, psd, o); !bad) return std::unexpected(bad.error());
  Params q{std::log(o.natural_frequency_hz), std::log(o.damping_ratio), std::log(o.peak_level),
           std::log(std::max(o.noise_floor, o.peak_level * o.min_relative_floor))};
  ceres::Problem problem;
  std::size_t lines = 0;
  for (std::size_t k = 0; k < psd.size(); ++k) {
    if (!usable_line(frequency_hz[k], psd[k])) continue;
    problem.AddResidualBlock(new LineDeviance(frequency_hz[k], psd[k], o.dof, o.numerator_power),
                             nullptr, &q.ln_fn, &q.ln_zeta, &q.ln_a, &q.ln_n0);
    ++lines;
  }
  if (lines < 8) {
    return make_error(ErrorCode::kNotIdentifiable, "PSD fit: fewer than 8 usable lines");
  }
  const double ln_floor_min = q.ln_a + std::log(o.min_relative_floor);
  // The floor and the peak level cannot exceed the largest line by much: bounds that keep the
  // solver from steps where S overflows.
  const double ln_psd_max = std::log(*std::max_element(psd.begin(), psd.end())) + 2.0;
  problem.SetParameterLowerBound(&q.ln_n0, 0, ln_floor_min);
  problem.SetParameterUpperBound(&q.ln_n0, 0, ln_psd_max);
  problem.SetParameterUpperBound(&q.ln_a, 0, ln_psd_max + 2.0);
  q.ln_n0 = std::min(q.ln_n0, ln_psd_max - 1.0);
  q.ln_a = std::min(q.ln_a, ln_psd_max + 1.0);
  problem.SetParameterUpperBound(&q.ln_zeta, 0, 0.0);  // zeta < 1: a resonance
  detail::SolverSettings so;
  so.max_iterations = o.max_iterations;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-10;  // Ceres' default, as the fit was measured with
  const ceres::Solver::Summary summary = detail::solve(problem, so);

  PsdFitResult r;
  r.lines = lines;
  r.numerator_power = o.numerator_power;
  r.natural_frequency_hz = std::exp(q.ln_fn);
  r.damping_ratio = std::exp(q.ln_zeta);
  r.peak_level = std::exp(q.ln_a);
  r.noise_floor = std::exp(q.ln_n0);
  r.deviance = 2.0 * summary.final_cost;
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.termination = summary.message;
  r.iterations = static_cast<int>(summary.iterations.size());
  // The floor is unresolved when the Fisher information of ln N0 alone is under 1 (its ln
  // has a std above 1 even were the rest known) or it sits at its bound: it is then held fixed
  // for the covariance, as a known quantity.
  r.floor_at_bound = q.ln_n0 < ln_floor_min + 0.01 || floor_information(frequency_hz, psd, r, o) < 1.0;
  r.natural_frequency_hz_std = std::numeric_limits<double>::quiet_NaN();
  r.damping_ratio_std = r.natural_frequency_hz_std;
  if (summary.IsSolutionUsable()) {
    // An unresolved floor (grad ln S ~ 0 in ln N0) makes the information singular: then the
    // floor is held fixed, as a known quantity.
    r.covariance_ok = whittle_covariance(frequency_hz, psd, q, o, r.floor_at_bound, r);
    if (!r.covariance_ok && !r.floor_at_bound) {
      r.covariance_ok = whittle_covariance(frequency_hz, psd, q, o, true, r);
    }
  }
  return r;
}

Expected<PsdFitResult> fit_output_spectrum_any_quantity(std::span<const double> frequency_hz,
                                                       std::span<const double> psd,
                                                       PsdFitOptions options) {
  std::optional<PsdFitResult> best;
  Error last{ErrorCode::kNotIdentifiable, "no spectral fit", {}, 0, 0};
  for (int power = 0; power <= 2; ++power) {
    options.numerator_power = power;
    auto fit = fit_output_spectrum(frequency_hz, psd, options);
    if (!fit) {
      last = fit.error();
      continue;
    }
    if (!best || fit->deviance < best->deviance) best = *fit;
  }
  if (!best) return std::unexpected(last);
  return *best;
}

}  // namespace sdofid
