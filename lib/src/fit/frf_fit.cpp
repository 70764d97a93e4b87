// Nonlinear least-squares fit of an SDOF FRF with Ceres (THEORY.md sections 4-5).
#include "sdofid/fit/frf_fit.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <optional>

#include "fit/ceres_support.hpp"
#include "fit/frf_support.hpp"
#include "dsp/median.hpp"

namespace sdofid {
namespace {

using Complex = std::complex<double>;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kMaxDamping = 3.0;
constexpr double kMinDamping = 1e-8;
using detail::kSandwichRatio;
using detail::ShapeEval;
using detail::shape_with_derivatives;

// The data as the solver sees them: scaled to max |y| = 1, weights 1 / sigma normalised.
struct Data {
  std::vector<double> f;       // Hz
  std::vector<Complex> y;      // scaled (and conjugated) data; |H| in real part for magnitude
  std::vector<double> weight;  // 1 / sigma_j, median 1
  std::vector<double> x;       // f / f_ref
  std::vector<double> xu, xl;  // x^p, x^(p-2): the residual terms' basis
  double scale = 1.0;          // data = scale * y
  FrfModel model = FrfModel::kReceptance;
  int p = 0;
  bool magnitude = false;
  bool real_gain = false;  // complex data, G real
  bool upper = false, lower = false;
};

int linear_terms(const Data& d) {
  return d.magnitude ? 1 : 1 + (d.upper ? 1 : 0) + (d.lower ? 1 : 0);
}

class FrfCost final : public ceres::CostFunction {
 public:
  explicit FrfCost(const Data& data) : d_(data) {
    set_num_residuals(static_cast<int>(d_.f.size()) * (d_.magnitude ? 1 : 2));
    auto* sizes = mutable_parameter_block_sizes();
    sizes->push_back(2);
    sizes->push_back(d_.magnitude || d_.real_gain ? 1 : 2);
    if (!d_.magnitude && d_.upper) sizes->push_back(2);
    if (!d_.magnitude && d_.lower) sizes->push_back(2);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double fn = std::exp(parameters[0][0]);
    const double z = std::exp(parameters[0][1]);
    const std::size_t n = d_.f.size();
    if (d_.magnitude) {
      const double g = parameters[1][0];
      for (std::size_t j = 0; j < n; ++j) {
        const double w = d_.f[j] / fn;
        const ShapeEval s = shape_with_derivatives(d_.model, w, z);
        const double a = std::abs(s.h);
        const double wt = d_.weight[j];
        residuals[j] = wt * (g * a - d_.y[j].real());
        if (jacobians != nullptr) {
          const double inv = a > 0.0 ? 1.0 / a : 0.0;
          const double da_dw = (std::conj(s.h) * s.dh_dw).real() * inv;
          const double da_dz = (std::conj(s.h) * s.dh_dz).real() * inv;
          if (jacobians[0] != nullptr) {
            jacobians[0][2 * j + 0] = wt * g * da_dw * (-w);
            jacobians[0][2 * j + 1] = wt * g * da_dz * z;
          }
          if (jacobians[1] != nullptr) jacobians[1][j] = wt * a;
        }
      }
      return true;
    }
    const Complex g(parameters[1][0], d_.real_gain ? 0.0 : parameters[1][1]);
    const int gain_width = d_.real_gain ? 1 : 2;
    int block = 2;
    Complex u = 0.0, l = 0.0;
    int ub = -1, lb = -1;
    if (d_.upper) {
      ub = block++;
      u = Complex(parameters[ub][0], parameters[ub][1]);
    }
    if (d_.lower) {
      lb = block++;
      l = Complex(parameters[lb][0], parameters[lb][1]);
    }
    const Complex i(0.0, 1.0);
    for (std::size_t j = 0; j < n; ++j) {
      const double w = d_.f[j] / fn;
      const ShapeEval s = shape_with_derivatives(d_.model, w, z);
      const double xu = d_.xu[j];
      const double xl = d_.lower ? d_.xl[j] : 0.0;
      const Complex m = g * s.h + u * xu + l * xl;
      const double wt = d_.weight[j];
      const Complex r = wt * (m - d_.y[j]);
      residuals[2 * j] = r.real();
      residuals[2 * j + 1] = r.imag();
      if (jacobians == nullptr) continue;
      auto put = [&](int b, int width, int col, Complex v) {
        if (jacobians[b] == nullptr) return;
        jacobians[b][(2 * j) * static_cast<std::size_t>(width) + col] = wt * v.real();
        jacobians[b][(2 * j + 1) * static_cast<std::size_t>(width) + col] = wt * v.imag();
      };
      put(0, 2, 0, g * s.dh_dw * (-w));
      put(0, 2, 1, g * s.dh_dz * z);
      put(1, gain_width, 0, s.h);
      if (!d_.real_gain) put(1, 2, 1, i * s.h);
      if (ub >= 0) {
        put(ub, 2, 0, xu);
        put(ub, 2, 1, i * xu);
      }
      if (lb >= 0) {
        put(lb, 2, 0, xl);
        put(lb, 2, 1, i * xl);
      }
    }
    return true;
  }

 private:
  const Data& d_;
};

// Variable projection: the linear coefficients (gain, U, L) for fixed (f_n, zeta) and the
// weighted residual sum of squares.
struct Linear {
  Complex coef[3];  // gain, then U and L when fitted
  int count = 0;
  double rss = std::numeric_limits<double>::infinity();
};

Linear solve_linear(const Data& d, double fn, double z) {
  Linear out;
  const std::size_t n = d.f.size();
  if (d.magnitude) {
    double saa = 0.0, say = 0.0, syy = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double a = std::abs(frf_shape(d.model, d.f[j] / fn, z));
      const double w2 = d.weight[j] * d.weight[j];
      saa += w2 * a * a;
      say += w2 * a * d.y[j].real();
      syy += w2 * d.y[j].real() * d.y[j].real();
    }
    if (!(saa > 0.0)) return out;
    const double g = say / saa;
    out.coef[0] = Complex(g, 0.0);
    out.count = 1;
    out.rss = std::max(0.0, syy - g * say);
    return out;
  }
  if (!d.upper && !d.lower) {
    // The gain alone: G = sum w^2 conj(h) y / sum w^2 |h|^2 (its real part when G is real).
    double shh = 0.0, syy = 0.0;
    Complex shy = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double w2 = d.weight[j] * d.weight[j];
      const Complex h = frf_shape(d.model, d.f[j] / fn, z);
      shh += w2 * std::norm(h);
      shy += w2 * std::conj(h) * d.y[j];
      syy += w2 * std::norm(d.y[j]);
    }
    if (!(shh > 0.0)) return out;
    const Complex g = d.real_gain ? Complex(shy.real() / shh, 0.0) : shy / shh;
    out.coef[0] = g;
    out.count = 1;
    // sum w^2 |y - g h|^2 expanded.
    out.rss = std::max(0.0, syy - 2.0 * (std::conj(g) * shy).real() + std::norm(g) * shh);
    return out;
  }
  // Normal equations of the weighted basis with real and imaginary parts stacked: the gain
  // (1 real column when it is real, 2 otherwise) and 2 per residual term; unused rows are
  // padded with the identity so that the solve keeps a fixed size.
  const int k = (d.real_gain ? 1 : 2) + (d.upper ? 2 : 0) + (d.lower ? 2 : 0);
  Eigen::Matrix<double, 6, 6> gram = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  Complex basis[6];
  const Complex i(0.0, 1.0);
  double syy = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    const double w2 = d.weight[j] * d.weight[j];
    const Complex h = frf_shape(d.model, d.f[j] / fn, z);
    int c = 0;
    basis[c++] = h;
    if (!d.real_gain) basis[c++] = i * h;
    if (d.upper) {
      basis[c++] = d.xu[j];
      basis[c++] = i * d.xu[j];
    }
    if (d.lower) {
      basis[c++] = d.xl[j];
      basis[c++] = i * d.xl[j];
    }
    for (int a = 0; a < k; ++a) {
      rhs(a) += w2 * (std::conj(basis[a]) * d.y[j]).real();
      for (int b = a; b < k; ++b) gram(a, b) += w2 * (std::conj(basis[a]) * basis[b]).real();
    }
    syy += w2 * std::norm(d.y[j]);
  }
  for (int a = 0; a < 6; ++a) {
    if (a >= k) gram(a, a) = 1.0;
    for (int b = 0; b < a; ++b) gram(a, b) = gram(b, a);
  }
  const Eigen::Matrix<double, 6, 1> x = gram.ldlt().solve(rhs);
  if (!x.allFinite()) return out;
  int c = 0;
  out.coef[out.count++] = d.real_gain ? Complex(x(c++), 0.0) : Complex(x(0), x(1));
  if (!d.real_gain) c = 2;
  if (d.upper) {
    out.coef[out.count++] = Complex(x(c), x(c + 1));
    c += 2;
  }
  if (d.lower) out.coef[out.count++] = Complex(x(c), x(c + 1));
  // At the least-squares solution, rss = y'y - x' rhs.
  out.rss = std::max(0.0, syy - x.head(k).dot(rhs.head(k)));
  return out;
}

}  // namespace

std::vector<double> coherence_noise_std(std::span<const Complex> response,
                                        std::span<const double> coherence) {
  std::vector<double> out(response.size(), 1.0);
  if (coherence.size() != response.size()) return out;
  double largest = 0.0;
  for (const Complex& h : response) largest = std::max(largest, std::abs(h));
  const double floor = 0.02 * largest;
  for (std::size_t j = 0; j < response.size(); ++j) {
    const double g2 = std::clamp(coherence[j], 0.05, 0.98);
    out[j] = std::max(std::abs(response[j]), floor) * std::sqrt((1.0 - g2) / g2);
    if (!(out[j] > 0.0)) out[j] = 1.0;
  }
  return out;
}

namespace {

// The start search's grids over (f_n, ln zeta): 25 x 21 points over +-3 half-power bandwidths
// of the start (at least +-3 lines) and zeta / 30 .. 10 zeta, then two rounds of 13 x 13 over
// +-3 steps of the last grid around its best point: a half-power start whose width a noise
// spike or leakage made several times too narrow or too wide still lands in the right basin.
constexpr int kCoarseLines = 25, kCoarseZetas = 21, kFineSteps = 13, kSearchRounds = 3;
constexpr double kSearchBandwidths = 3.0, kSearchLines = 3.0;
constexpr double kSearchZetaBelow = 30.0, kSearchZetaAbove = 10.0;
// The data's frequencies bound f_n to [f_min / 2, 2 f_max]; starts are kept just inside.
constexpr double kInsideBound = 1.0001;

// The fit's size: lines used, parameters, residuals (2 a line for complex data).
struct FitSize {
  std::size_t lines = 0, params = 0, residuals = 0;
};

// The model's terms: the shape, the numerator power, which gain and residual terms are fitted.
void set_model(const FrfFitOptions& options, Data& d) {
  d.model = options.model;
  d.p = numerator_power(options.model);
  d.magnitude = options.magnitude_only;
  d.real_gain = options.real_gain && !d.magnitude;
  d.upper = options.upper_residual && !d.magnitude;
  d.lower = options.lower_residual && !d.magnitude;
}

// The lines the fit uses (f > 0, a finite positive noise std when weighted), scaled to
// max |y| = 1 with weights of median 1; refused for non-finite values and too few lines.
Expected<FitSize> fit_data(std::span<const double> frequency_hz, std::span<const Complex> response,
                           std::span<const double> noise_std, const FrfFitOptions& options,
                           Data& d) {
  const std::size_t n = frequency_hz.size();
  set_model(options, d);
  const double f_ref = options.initial_natural_frequency_hz;
  double largest = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    if (!std::isfinite(frequency_hz[j]) || !std::isfinite(response[j].real()) ||
        !std::isfinite(response[j].imag()))
      return make_error(ErrorCode::kInvalidArgument, "fit_frf: a value is not finite");
    // The residual terms need f > 0 (x^(p-2)); so does nothing else, but DC lines carry no
    // information about the resonance, so they are left out throughout.
    if (!(frequency_hz[j] > 0.0)) continue;
    double wt = 1.0;
    if (!noise_std.empty()) {
      if (!(noise_std[j] > 0.0) || !std::isfinite(noise_std[j])) continue;
      wt = 1.0 / noise_std[j];
    }
    d.f.push_back(frequency_hz[j]);
    Complex y = response[j];
    if (d.magnitude) y = Complex(std::abs(y.real()), 0.0);
    if (options.conjugate) y = std::conj(y);
    d.y.push_back(y);
    d.weight.push_back(wt);
    const double x = frequency_hz[j] / f_ref;
    d.x.push_back(x);
    d.xu.push_back(std::pow(x, d.p));
    d.xl.push_back(std::pow(x, d.p - 2));
    largest = std::max(largest, std::abs(y));
  }
  FitSize size;
  size.lines = d.f.size();
  const int linear = linear_terms(d);
  size.params = 2 + static_cast<std::size_t>(d.magnitude ? 1 : 2 * linear - (d.real_gain ? 1 : 0));
  size.residuals = size.lines * (d.magnitude ? 1 : 2);
  if (size.residuals < size.params + 1)
    return make_error(ErrorCode::kInvalidArgument, "fit_frf: " + std::to_string(size.lines) +
                                                       " lines are too few for " +
                                                       std::to_string(size.params) + " parameters");
  if (!(largest > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "fit_frf: the FRF is zero on every line");
  d.scale = largest;
  for (Complex& y : d.y) y /= largest;
  const double wmed = detail::median(d.weight);
  for (double& w : d.weight) w /= wmed;
  return size;
}

// The start search: grids of the variable-projection cost (the linear solve's RSS) over
// (f_n, ln zeta) around the start, keeping the best point.
void search_start(const Data& d, double& fn0, double& z0) {
  const std::size_t lines = d.f.size();
  const double f_min = d.f.front(), f_max = d.f.back();
  // Median line spacing near the start sets the smallest meaningful step in f_n.
  std::vector<double> spacing;
  for (std::size_t j = 1; j < lines; ++j) spacing.push_back(d.f[j] - d.f[j - 1]);
  const double df = detail::median(spacing);
  double half_f = std::max(kSearchBandwidths * 2.0 * z0 * fn0, kSearchLines * df);
  double lz_lo = std::log(z0 / kSearchZetaBelow), lz_hi = std::log(z0 * kSearchZetaAbove);
  double best_rss = solve_linear(d, fn0, z0).rss;
  for (int round = 0; round < kSearchRounds; ++round) {
    // A coarse grid over the whole range, then two finer ones around the best point.
    const int kNf = round == 0 ? kCoarseLines : kFineSteps, kNz = round == 0 ? kCoarseZetas : kFineSteps;
    const double cf = fn0;
    const double step_f = 2.0 * half_f / (kNf - 1), step_z = (lz_hi - lz_lo) / (kNz - 1);
    for (int a = 0; a < kNf; ++a) {
      const double fn = cf - half_f + step_f * a;
      if (!(fn > 0.5 * f_min) || !(fn < 2.0 * f_max)) continue;
      for (int b = 0; b < kNz; ++b) {
        const double z = std::exp(lz_lo + step_z * b);
        if (z < kMinDamping || z > kMaxDamping) continue;
        const double rss = solve_linear(d, fn, z).rss;
        if (rss < best_rss) {
          best_rss = rss;
          fn0 = fn;
          z0 = z;
        }
      }
    }
    half_f = 3.0 * step_f;
    lz_lo = std::log(z0) - 3.0 * step_z;
    lz_hi = std::log(z0) + 3.0 * step_z;
  }
}

// The parameter blocks: [ln f_n, ln zeta], gain, U, L (each started linearly).
struct Blocks {
  std::vector<double> theta, gain, upper, lower;
};

Blocks initial_blocks(const Data& d, double fn0, double z0) {
  const Linear start = solve_linear(d, fn0, z0);
  Blocks b;
  b.theta = {std::log(fn0), std::log(z0)};
  b.gain.assign(d.magnitude || d.real_gain ? 1 : 2, 0.0);
  b.upper.assign(2, 0.0);
  b.lower.assign(2, 0.0);
  if (start.count > 0) {
    b.gain[0] = start.coef[0].real();
    if (b.gain.size() == 2) b.gain[1] = start.coef[0].imag();
    std::size_t c = 1;
    if (d.upper && c < static_cast<std::size_t>(start.count)) {
      b.upper = {start.coef[c].real(), start.coef[c].imag()};
      ++c;
    }
    if (d.lower && c < static_cast<std::size_t>(start.count))
      b.lower = {start.coef[c].real(), start.coef[c].imag()};
  } else {
    b.gain[0] = 1.0;
  }
  return b;
}

// The fitted values of the blocks, and the solver's account.
FrfFitResult fit_result(const Data& d, const Blocks& b, const FrfFitOptions& options,
                        const FitSize& size, const ceres::Solver::Summary& summary) {
  FrfFitResult r;
  r.model = d.model;
  r.magnitude_only = d.magnitude;
  r.conjugate = options.conjugate;
  r.reference_frequency_hz = options.initial_natural_frequency_hz;
  r.natural_frequency_hz = std::exp(b.theta[0]);
  r.damping_ratio = std::exp(b.theta[1]);
  r.real_gain = d.real_gain;
  r.gain = d.magnitude   ? Complex(std::abs(b.gain[0]) * d.scale, 0.0)
           : d.real_gain ? Complex(b.gain[0] * d.scale, 0.0)
                         : Complex(b.gain[0], b.gain[1]) * d.scale;
  if (d.upper) r.upper_residual = Complex(b.upper[0], b.upper[1]) * d.scale;
  if (d.lower) r.lower_residual = Complex(b.lower[0], b.lower[1]) * d.scale;
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.termination = summary.message;
  r.iterations = detail::iterations(summary);
  r.residuals = size.residuals;
  r.parameters = size.params;
  r.weighted_cost = summary.final_cost;
  return r;
}

// The standard errors of |G| and arg G from the gain block's covariance `cg` (scaled by s2).
void gain_std(const Data& d, const Blocks& b, const double* cg, double s2, FrfFitResult& r) {
  const std::vector<double>& gain = b.gain;
  if (gain.size() == 1) {
    r.gain_abs_std = std::sqrt(std::max(0.0, cg[0] * s2)) * d.scale;
    if (d.real_gain) r.gain_phase_std_rad = 0.0;
    return;
  }
  const double ga = std::hypot(gain[0], gain[1]);
  if (!(ga > 0.0)) return;
  const double v = (gain[0] * gain[0] * cg[0] + 2.0 * gain[0] * gain[1] * cg[1] +
                    gain[1] * gain[1] * cg[3]) /
                   (ga * ga);
  r.gain_abs_std = std::sqrt(std::max(0.0, v * s2)) * d.scale;
  // arg G = atan2(g_im, g_re): gradient (-g_im, g_re) / |G|^2.
  const double vp = (gain[1] * gain[1] * cg[0] - 2.0 * gain[0] * gain[1] * cg[1] +
                     gain[0] * gain[0] * cg[3]) /
                    (ga * ga * ga * ga);
  r.gain_phase_std_rad = std::sqrt(std::max(0.0, vp * s2));
}

// Where the noise grows with |H| (multiplicative noise: the Breusch-Pagan test fires, or, with
// too few lines at a sharp resonance for that test, the sandwich's std exceeds kSandwichRatio
// times the classical one), s^2 (J^T J)^-1 understates the
// standard errors of f_n and zeta (the lines at the resonance carry both the information and
// the most noise): they are then the larger of it and the sandwich's
// (detail::sandwich_covariance, one group per line; bench/coverage.cpp measures both).
void widen_by_sandwich(const Data& d, Blocks& b, ceres::Problem& problem, FrfFitResult& r) {
  std::vector<double*> blocks = {b.theta.data(), b.gain.data()};
  if (d.upper) blocks.push_back(b.upper.data());
  if (d.lower) blocks.push_back(b.lower.data());
  const int gs = d.magnitude ? 1 : 2;
  std::vector<double> res;
  const auto c = detail::sandwich_covariance(problem, blocks, gs, &res);
  if (!c || !((*c)(0, 0) >= 0.0) || !((*c)(1, 1) >= 0.0)) return;
  const double fn_std = r.natural_frequency_hz * std::sqrt((*c)(0, 0));
  const double z_std = r.damping_ratio * std::sqrt((*c)(1, 1));
  const bool far_apart = fn_std > kSandwichRatio * r.natural_frequency_hz_std ||
                         z_std > kSandwichRatio * r.damping_ratio_std;
  r.noise_grows_with_magnitude =
      detail::noise_grows_with_magnitude(d.y, res, static_cast<std::size_t>(gs));
  if (!far_apart && !r.noise_grows_with_magnitude) return;
  r.heteroscedastic = true;
  r.natural_frequency_hz_std = std::max(r.natural_frequency_hz_std, fn_std);
  r.damping_ratio_std = std::max(r.damping_ratio_std, z_std);
}

// Standard errors: Ceres covariance (J^T J)^-1 times the residual variance 2 cost / (m - p).
void standard_errors(const Data& d, Blocks& b, const FitSize& size, ceres::Problem& problem,
                     const ceres::Solver::Summary& summary, FrfFitResult& r) {
  const double s2 = 2.0 * summary.final_cost / static_cast<double>(size.residuals - size.params);
  ceres::Covariance covariance(detail::covariance_options(-1));  // pseudo-inverse
  std::vector<std::pair<const double*, const double*>> pairs = {{b.theta.data(), b.theta.data()},
                                                                {b.gain.data(), b.gain.data()}};
  if (!detail::compute_covariance(covariance, pairs, problem, summary)) return;
  double ct[4], cg[4] = {0, 0, 0, 0};
  covariance.GetCovarianceBlock(b.theta.data(), b.theta.data(), ct);
  covariance.GetCovarianceBlock(b.gain.data(), b.gain.data(), cg);
  if (!(std::isfinite(ct[0]) && std::isfinite(ct[3]) && ct[0] >= 0.0 && ct[3] >= 0.0)) return;
  r.covariance_ok = true;
  r.natural_frequency_hz_std = r.natural_frequency_hz * std::sqrt(ct[0] * s2);
  r.damping_ratio_std = r.damping_ratio * std::sqrt(ct[3] * s2);
  widen_by_sandwich(d, b, problem, r);
  r.correlation_fn_zeta = ct[0] > 0.0 && ct[3] > 0.0 ? ct[1] / std::sqrt(ct[0] * ct[3]) : kNan;
  gain_std(d, b, cg, s2, r);
}

// Unweighted quality in the data's units.
void unweighted_quality(const Data& d, const FitSize& size, const FrfFitOptions& options,
                        FrfFitResult& r) {
  const std::size_t lines = size.lines;
  std::vector<double> used_f(d.f);
  const std::vector<Complex> model = evaluate_frf_fit(r, used_f);
  Complex mean = 0.0;
  for (std::size_t j = 0; j < lines; ++j) mean += d.y[j];
  mean /= static_cast<double>(lines);
  double ss_res = 0.0, ss_tot = 0.0;
  for (std::size_t j = 0; j < lines; ++j) {
    Complex y = d.y[j] * d.scale;
    Complex m = model[j];
    if (options.conjugate && !d.magnitude) m = std::conj(m);  // compare in the fitted convention
    ss_res += std::norm(m - y);
    ss_tot += std::norm(y - mean * d.scale);
  }
  const detail::QualityNumbers q =
      detail::quality_numbers(ss_res, ss_tot, static_cast<double>(size.residuals - size.params), kNan);
  r.r_squared = q.r_squared;
  r.nrmse = q.nrmse;
  r.residual_rms = q.residual_rms;
}

}  // namespace

Expected<FrfFitResult> fit_frf(std::span<const double> frequency_hz,
                               std::span<const Complex> response, std::span<const double> noise_std,
                               const FrfFitOptions& options) {
  const std::size_t n = frequency_hz.size();
  if (response.size() != n || (!noise_std.empty() && noise_std.size() != n))
    return make_error(ErrorCode::kInvalidArgument,
                      "fit_frf: frequency, response and noise_std differ in length");
  if (!(options.initial_natural_frequency_hz > 0.0) || !(options.initial_damping_ratio > 0.0) ||
      !std::isfinite(options.initial_natural_frequency_hz) ||
      !std::isfinite(options.initial_damping_ratio))
    return make_error(ErrorCode::kInvalidArgument,
                      "fit_frf: the start values of f_n and zeta must be positive");
  Data d;
  const Expected<FitSize> size = fit_data(frequency_hz, response, noise_std, options, d);
  if (!size) return std::unexpected(size.error());
  const double f_min = d.f.front(), f_max = d.f.back();
  double fn0 = std::clamp(options.initial_natural_frequency_hz, 0.5 * f_min * kInsideBound,
                          2.0 * f_max / kInsideBound);
  double z0 = std::clamp(options.initial_damping_ratio, kMinDamping * kInsideBound,
                         kMaxDamping / kInsideBound);
  if (options.initial_search) search_start(d, fn0, z0);
  Blocks b = initial_blocks(d, fn0, z0);

  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  std::vector<double*> blocks = {b.theta.data(), b.gain.data()};
  if (d.upper) blocks.push_back(b.upper.data());
  if (d.lower) blocks.push_back(b.lower.data());
  problem.AddResidualBlock(new FrfCost(d), nullptr, blocks);
  problem.SetParameterLowerBound(b.theta.data(), 0, std::log(0.5 * f_min));
  problem.SetParameterUpperBound(b.theta.data(), 0, std::log(2.0 * f_max));
  problem.SetParameterLowerBound(b.theta.data(), 1, std::log(kMinDamping));
  problem.SetParameterUpperBound(b.theta.data(), 1, std::log(kMaxDamping));
  detail::SolverSettings settings;  // the defaults: DENSE_QR, tolerances 1e-15 / 1e-14 / 1e-20
  settings.max_iterations = std::max(1, options.max_iterations);
  const ceres::Solver::Summary summary = detail::solve(problem, settings);

  FrfFitResult r = fit_result(d, b, options, *size, summary);
  standard_errors(d, b, *size, problem, summary, r);
  unweighted_quality(d, *size, options, r);
  return r;
}

std::vector<Complex> evaluate_frf_fit(const FrfFitResult& fit, std::span<const double> f) {
  std::vector<Complex> out(f.size());
  const int p = numerator_power(fit.model);
  for (std::size_t j = 0; j < f.size(); ++j) {
    const Complex h = frf_shape(fit.model, f[j] / fit.natural_frequency_hz, fit.damping_ratio);
    if (fit.magnitude_only) {
      out[j] = Complex(std::abs(fit.gain) * std::abs(h), 0.0);
      continue;
    }
    Complex m = fit.gain * h;
    if (fit.reference_frequency_hz > 0.0 && f[j] > 0.0) {
      const double x = f[j] / fit.reference_frequency_hz;
      if (fit.upper_residual != Complex(0.0)) m += fit.upper_residual * std::pow(x, p);
      if (fit.lower_residual != Complex(0.0)) m += fit.lower_residual * std::pow(x, p - 2);
    }
    out[j] = fit.conjugate ? std::conj(m) : m;
  }
  return out;
}


namespace {

// Iteratively reweighted least squares for a variance that grows with the signal (Carroll &
// Ruppert 1988, "Transformation and Weighting in Regression", section 2.1: generalised least
// squares with an estimated variance function; two iterations from the unweighted fit attain
// the efficiency of known weights, more add nothing asymptotically).
constexpr int kReweightPasses = 2;
// The variance function's smallest value relative to its largest: sigma within 60 dB of each
// other (a convention: the floor coherence_noise_std puts at 0.02 max|H| is for noisy measured
// |H|; here |H_model| is smooth, and a floor that low leaves 1 / |H| unchanged over the
// 0.1-2 f_n tables of bench/coverage.cpp), so that a line where the model is near zero cannot
// take a weight without bound.
constexpr double kMinVarianceRatio = 1e-6;
// The weighted refit is kept when its noise model explains the residuals better than constant
// noise by a likelihood ratio 2 ln LR = m ln(cost_constant / cost_weighted) (both Gaussian, one
// scale parameter each, so the difference of their BICs too) beyond 10: "very strong" evidence
// (Kass & Raftery 1995, J. Am. Stat. Assoc. 90, 773, section 3.2). On white noise the
// Breusch-Pagan test's level is 0.1 %, but the sandwich's ratio to the classical std also asks
// for the refit there (with one line in the half-power band, on about half the records of
// bench/coverage.cpp's white control): this keeps those unweighted.
constexpr double kMinLikelihoodRatio = 10.0;
// Residuals below 1 ppm of |H| are the fit's rounding (1e-13 relative on noise-free tables:
// tests/pipeline/identify_frf_test.cpp NoiseFreeEveryModel), which grows with |H| too; no
// measured FRF is that clean (a coherence of 1 - 1e-12), so no refit below it.
constexpr double kMinRelativeNoise = 1e-6;

// The data as fit_frf sees them (|H| for magnitude-only fits, conjugated when fitted so) and the
// model of `fit` there, lines with f > 0 only.
struct LinesAndModel {
  std::vector<double> f;
  std::vector<Complex> y, m;
};

LinesAndModel lines_and_model(std::span<const double> frequency_hz,
                              std::span<const Complex> response, const FrfFitResult& fit) {
  LinesAndModel out;
  for (std::size_t j = 0; j < frequency_hz.size(); ++j) {
    if (!(frequency_hz[j] > 0.0)) continue;
    out.f.push_back(frequency_hz[j]);
    out.y.push_back(fit.magnitude_only ? Complex(std::abs(response[j].real()), 0.0) : response[j]);
  }
  out.m = evaluate_frf_fit(fit, out.f);
  return out;
}

// sigma_j^2 = b |H_model_j|^2 + a, b the mean of |e_j|^2 / |H_model_j|^2 over the lines (the
// maximum-likelihood b of Gaussian noise of that variance: b = p^2 for H (1 + eps),
// E|eps|^2 = p^2), a = kMinVarianceRatio b max |H_model|^2 the floor. An additive term
// estimated from the residuals as well (a + b |H|^2 by least squares of |e_j|^2) was tried and
// dropped: with one to four lines in the half-power band its a comes out 10-100 x too large,
// the lines off resonance then take too small a weight, their small weighted residuals pull s^2
// down and the std of f_n and zeta came out 20-30 % short (tests/fit/frf_fit_test.cpp's
// configurations: z-score std 1.2-1.33 against 0.87-1.07 with a = 0). Where an additive floor
// dominates off resonance, 1 / |H| overweights those lines: s^2 then grows and the std errs
// large, not small. Nothing when the residuals are zero or not finite.
std::optional<FrfNoiseModel> variance_function(const LinesAndModel& lm) {
  double largest = 0;
  for (const Complex& m : lm.m) largest = std::max(largest, std::norm(m));
  const double floor = kMinVarianceRatio * largest;
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t j = 0; j < lm.f.size(); ++j) {
    const double x = std::max(std::norm(lm.m[j]), floor), u = std::norm(lm.y[j] - lm.m[j]);
    if (!(x > 0.0) || !std::isfinite(x) || !std::isfinite(u)) continue;
    sum += u / x;
    ++count;
  }
  if (count == 0 || !(sum > 0.0) || !std::isfinite(sum)) return std::nullopt;
  FrfNoiseModel n;
  n.relative_variance = sum / static_cast<double>(count);
  n.additive_variance = n.relative_variance * floor;
  return n;
}

}  // namespace

double FrfNoiseModel::variance(double model_norm) const {
  return additive_variance + relative_variance * model_norm;
}

Expected<FrfFitResult> refit_for_growing_noise(std::span<const double> frequency_hz,
                                               std::span<const Complex> response,
                                               const FrfFitResult& first,
                                               const FrfFitOptions& options) {
  if (response.size() != frequency_hz.size())
    return make_error(ErrorCode::kInvalidArgument,
                      "refit_for_growing_noise: frequency and response differ in length");
  FrfFitResult fit = first;
  std::optional<FrfNoiseModel> noise;
  bool refitted = false;
  for (int pass = 0; pass < kReweightPasses; ++pass) {
    const LinesAndModel lm = lines_and_model(frequency_hz, response, fit);
    const std::optional<FrfNoiseModel> next = variance_function(lm);
    if (!next || !(next->relative_variance > kMinRelativeNoise * kMinRelativeNoise)) break;
    noise = next;
    std::vector<double> sigma(frequency_hz.size(), 0.0);
    const std::vector<Complex> model = evaluate_frf_fit(fit, frequency_hz);
    for (std::size_t j = 0; j < sigma.size(); ++j) sigma[j] = std::sqrt(noise->variance(std::norm(model[j])));
    FrfFitOptions o = options;
    o.initial_natural_frequency_hz = fit.natural_frequency_hz;
    o.initial_damping_ratio = fit.damping_ratio;
    o.initial_search = false;  // from the previous pass's solution
    Expected<FrfFitResult> r = fit_frf(frequency_hz, response, sigma, o);
    if (!r || !r->converged || !r->covariance_ok) break;
    // fit_frf scales the weights to median 1; on the scale of sigma's geometric mean 1 instead,
    // 2 cost is the weighted RSS whose m ln(2 cost / m) is the Gaussian -2 log-likelihood up to
    // the same constant as an unweighted fit's (sum ln sigma_j = 0), so BICs still compare.
    std::vector<double> inverse;
    double log_sum = 0.0;
    for (std::size_t j = 0; j < sigma.size(); ++j) {
      if (!(frequency_hz[j] > 0.0)) continue;
      inverse.push_back(1.0 / sigma[j]);
      log_sum += std::log(sigma[j]);
    }
    const double med = detail::median(inverse);
    const double geometric = std::exp(log_sum / static_cast<double>(inverse.size()));
    r->weighted_cost *= med * med * geometric * geometric;
    fit = std::move(*r);
    refitted = true;
  }
  if (!refitted)
    return make_error(ErrorCode::kNotIdentifiable,
                      "refit_for_growing_noise: the noise does not grow with |H|, or the weighted "
                      "refit did not converge");
  const double m = static_cast<double>(fit.residuals);
  const double ratio = m * std::log(first.weighted_cost / fit.weighted_cost);
  if (!(ratio > kMinLikelihoodRatio))
    return make_error(ErrorCode::kNotIdentifiable,
                      "refit_for_growing_noise: noise proportional to |H| fits no better than "
                      "constant noise (2 ln LR = " + std::to_string(ratio) + ")");
  fit.noise_model = noise;
  fit.noise_model->likelihood_ratio = ratio;
  return fit;
}
}  // namespace sdofid
