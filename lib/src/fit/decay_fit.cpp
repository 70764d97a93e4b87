#include "sdofid/fit/decay_fit.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <system_error>
#include <thread>

#include "fit/ceres_support.hpp"
#include "sdofid/model/oscillator.hpp"

namespace sdofid {
namespace {

// Parameter layout: per mode [ln w_n, ln zeta, a, b], then c0 and (with drift) c1.
constexpr int kPerMode = 4;
// Records longer than this are fitted by Ceres on a strided subset, then polished on all samples.
constexpr std::size_t kDirectFitSamples = 1u << 12;

struct Layout {
  int modes = 1;
  bool drift = false;
  [[nodiscard]] int size() const { return kPerMode * modes + 1 + (drift ? 1 : 0); }
  [[nodiscard]] int offset_index() const { return kPerMode * modes; }
};

// The sample times relative to the first, tau_i = t_i - t_0. A sampled record is uniform
// (tau_i = i dt, time stamps within 1 % of a sample interval of that grid: rounded stamps of a
// uniformly sampled record), and then its basis is evaluated by a complex recurrence instead of
// exp, cos and sin a sample, and no tau vector is stored.
struct Grid {
  std::span<const double> time_s;
  double dt = 0.0;  // > 0: uniform
  [[nodiscard]] double tau(std::size_t i) const {
    return dt > 0.0 ? static_cast<double>(i) * dt : time_s[i] - time_s[0];
  }
};

Grid make_grid(std::span<const double> time_s) {
  Grid g{time_s, 0.0};
  const std::size_t n = time_s.size();
  if (n < 3) return g;
  const double dt = (time_s[n - 1] - time_s[0]) / static_cast<double>(n - 1);
  if (!(dt > 0.0)) return g;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(std::abs(time_s[i] - time_s[0] - static_cast<double>(i) * dt) <= 0.01 * dt)) return g;
  }
  g.dt = dt;
  return g;
}

// The model and its gradient on a block of at most kBlock consecutive samples, column-wise
// (structure of arrays, so that the loops vectorise): rows(k, j) = d model(tau_k) / d p_j.
constexpr Eigen::Index kBlock = 256;
using BlockMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kBlock>;
using BlockVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kBlock>;

// The basis of one mode on a block: ec, es and their derivatives by w_n and zeta.
struct BasisBlock {
  std::array<double, kBlock> t, ec, es, dec_dwn, dec_dzeta, des_dwn, des_dzeta;
};

// What a pass over the samples needs: the model only, the model and the basis of the linear
// parameters (ec, es of each mode, offset, drift), or the whole Jacobian.
enum class Need { kModel, kBasis, kJacobian };

// b = free_basis(tau(lo + k), wn, zeta) for k < count (the derivatives only with
// `derivatives`). On a uniform grid of an under-damped mode, e^{(-alpha + i w_d) tau} advances
// by one complex product a sample, re-anchored on the exact functions at the start of every
// block (the recurrence loses ~count ulp). Samples with w_d tau < 1 take the exact functions:
// there the derivatives below would cancel (t ec - es ~ tau^3).
void basis_block(const Grid& g, std::size_t lo, Eigen::Index count, double wn, double zeta,
                 bool derivatives, BasisBlock& b) {
  const double q = wn * wn * (1.0 - zeta * zeta);
  for (Eigen::Index k = 0; k < count; ++k) b.t[k] = g.tau(lo + static_cast<std::size_t>(k));
  Eigen::Index k_rec = 0;  // the first sample of the recurrence
  if (g.dt <= 0.0 || !(zeta < 0.95)) {
    k_rec = count;
  } else {
    while (k_rec < count && q * b.t[k_rec] * b.t[k_rec] < 1.0) ++k_rec;
  }
  for (Eigen::Index k = 0; k < k_rec; ++k) {
    const FreeBasis f = free_basis(b.t[k], wn, zeta);
    b.ec[k] = f.ec;
    b.es[k] = f.es;
    b.dec_dwn[k] = f.dec_dwn;
    b.dec_dzeta[k] = f.dec_dzeta;
    b.des_dwn[k] = f.des_dwn;
    b.des_dzeta[k] = f.des_dzeta;
  }
  if (k_rec == count) return;
  const double t_first = b.t[k_rec];
  const double alpha = zeta * wn, wd = std::sqrt(q), inv_wd = 1.0 / wd, inv_2q = 0.5 / q;
  const double q_wn = 2.0 * wn * (1.0 - zeta * zeta), q_zeta = -2.0 * wn * wn * zeta;
  // u = e^{(-alpha + i w_d) t}, stepped by s = e^{(-alpha + i w_d) dt}.
  const double step_abs = std::exp(-alpha * g.dt);
  const double sr = step_abs * std::cos(wd * g.dt), si = step_abs * std::sin(wd * g.dt);
  const double u_abs = std::exp(-alpha * t_first);
  double ur = u_abs * std::cos(wd * t_first), ui = u_abs * std::sin(wd * t_first);
  for (Eigen::Index k = k_rec; k < count; ++k) {
    b.ec[k] = ur;
    b.es[k] = ui * inv_wd;
    const double next_r = ur * sr - ui * si;
    ui = ur * si + ui * sr;
    ur = next_r;
  }
  if (!derivatives) return;
  // The closed forms of free_basis for q > 0 (THEORY.md section 2).
  for (Eigen::Index k = k_rec; k < count; ++k) {
    const double t = b.t[k], ec = b.ec[k], es = b.es[k];
    const double ec_q = -0.5 * t * es, es_q = (t * ec - es) * inv_2q;
    b.dec_dwn[k] = -t * zeta * ec + q_wn * ec_q;
    b.dec_dzeta[k] = -t * wn * ec + q_zeta * ec_q;
    b.des_dwn[k] = -t * zeta * es + q_wn * es_q;
    b.des_dzeta[k] = -t * wn * es + q_zeta * es_q;
  }
}

// Calls block_fn(first, count, model, rows) for consecutive blocks covering [lo, hi): the model
// at p on the block and, as `need` asks, its gradient with respect to p, one column a parameter
// (kBasis: only the columns of the linear parameters; the others are left unset).
template <typename BlockFn>
void for_each_block(const Grid& g, std::size_t lo, std::size_t hi, const double* p,
                    const Layout& layout, Need need, BlockFn&& block_fn) {
  const bool want_rows = need != Need::kModel;
  const auto modes = static_cast<std::size_t>(layout.modes);
  std::vector<double> wn(modes), zeta(modes);
  for (std::size_t m = 0; m < modes; ++m) {
    wn[m] = std::exp(p[kPerMode * m]);
    zeta[m] = std::exp(p[kPerMode * m + 1]);
  }
  auto basis = std::make_unique<BasisBlock>();
  BlockVector model(kBlock);
  BlockMatrix rows(kBlock, want_rows ? layout.size() : 0);
  const int off = layout.offset_index();
  for (std::size_t b0 = lo; b0 < hi; b0 += static_cast<std::size_t>(kBlock)) {
    const auto count = static_cast<Eigen::Index>(std::min<std::size_t>(kBlock, hi - b0));
    model.resize(count);
    if (want_rows) rows.resize(count, layout.size());
    model.setConstant(p[off]);
    for (std::size_t m = 0; m < modes; ++m) {
      BasisBlock& b = *basis;
      basis_block(g, b0, count, wn[m], zeta[m], need == Need::kJacobian, b);
      const double a = p[kPerMode * m + 2], c = p[kPerMode * m + 3];
      const Eigen::Map<const BlockVector> ec(b.ec.data(), count), es(b.es.data(), count);
      model += a * ec + c * es;
      if (want_rows) {
        const auto j = static_cast<Eigen::Index>(kPerMode * m);
        if (need == Need::kJacobian) {
          const Eigen::Map<const BlockVector> dcw(b.dec_dwn.data(), count),
              dsw(b.des_dwn.data(), count);
          const Eigen::Map<const BlockVector> dcz(b.dec_dzeta.data(), count),
              dsz(b.des_dzeta.data(), count);
          rows.col(j) = wn[m] * (a * dcw + c * dsw);
          rows.col(j + 1) = zeta[m] * (a * dcz + c * dsz);
        }
        rows.col(j + 2) = ec;
        rows.col(j + 3) = es;
      }
    }
    if (layout.drift || want_rows) {
      const Eigen::Map<const BlockVector> t(basis->t.data(), count);  // filled by basis_block
      if (layout.drift) model += p[off + 1] * t;
      if (want_rows) {
        rows.col(off).setOnes();
        if (layout.drift) rows.col(off + 1) = t;
      }
    }
    block_fn(b0, count, model, rows);
  }
}

// g += a^T a (lower triangle) column by column: for the few columns here, dot products of
// block-length columns beat a general rank-k update, which packs its operands first.
void add_gram(const BlockMatrix& a, Eigen::MatrixXd& g) {
  for (Eigen::Index i = 0; i < a.cols(); ++i) {
    for (Eigen::Index j = 0; j <= i; ++j) g(i, j) += a.col(i).dot(a.col(j));
  }
}

// One pass over the whole record (two threads): J^T J, J^T r and r^T r at p, without
// storing the Jacobian.
struct NormalEquations {
  Eigen::MatrixXd jtj;
  Eigen::VectorXd jtr;
  double rss = 0.0;
};

NormalEquations accumulate(const Grid& g, std::span<const double> x, const Layout& layout,
                           const std::vector<double>& p) {
  const int np = layout.size();
  // Each half of the record accumulates into its own lower triangle; summed and mirrored below.
  auto part = [&](std::size_t lo, std::size_t hi, NormalEquations& out) {
    out.jtj = Eigen::MatrixXd::Zero(np, np);
    out.jtr = Eigen::VectorXd::Zero(np);
    BlockVector res(kBlock);
    for_each_block(
        g, lo, hi, p.data(), layout, Need::kJacobian,
        [&](std::size_t b0, Eigen::Index count, const BlockVector& model, const BlockMatrix& rows) {
          res = model - Eigen::Map<const Eigen::VectorXd>(x.data() + b0, count);
          out.rss += res.squaredNorm();
          add_gram(rows, out.jtj);
          for (Eigen::Index j = 0; j < rows.cols(); ++j) out.jtr[j] += rows.col(j).dot(res);
        });
  };
  NormalEquations ne, b;
  // A thread costs tens of microseconds to start here: worth it only for long records (and
  // where none can be had, one thread does both halves).
  constexpr std::size_t kParallelSamples = std::size_t{1} << 15;
  const std::size_t mid = x.size() / 2;
  std::thread worker;
  if (x.size() >= kParallelSamples) {
    try {
      worker = std::thread([&] { part(mid, x.size(), b); });
    } catch (const std::system_error&) {
    }
  }
  part(0, mid, ne);
  if (worker.joinable()) {
    worker.join();
  } else {
    part(mid, x.size(), b);
  }
  ne.jtj += b.jtj;
  ne.jtr += b.jtr;
  const Eigen::MatrixXd full = ne.jtj.selfadjointView<Eigen::Lower>();
  ne.jtj = full;
  ne.rss += b.rss;
  return ne;
}

// The linearised problem compressed to P residuals: r_c(p) = R (p - p_hat) with R^T R = J^T J.
// Its covariance (computed by ceres::Covariance) equals (J^T J)^-1 of the full record.
class CompressedCost final : public ceres::CostFunction {
 public:
  CompressedCost(Eigen::MatrixXd r, std::vector<double> p_hat) : r_(std::move(r)), p_hat_(std::move(p_hat)) {
    set_num_residuals(static_cast<int>(r_.rows()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(r_.cols()));
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const auto n = r_.cols();
    for (Eigen::Index i = 0; i < r_.rows(); ++i) {
      double v = 0.0;
      for (Eigen::Index j = 0; j < n; ++j) {
        v += r_(i, j) * (parameters[0][j] - p_hat_[static_cast<std::size_t>(j)]);
        if (jacobians != nullptr && jacobians[0] != nullptr) jacobians[0][i * n + j] = r_(i, j);
      }
      residuals[i] = v;
    }
    return true;
  }

 private:
  Eigen::MatrixXd r_;
  std::vector<double> p_hat_;
};

class DecayCost final : public ceres::CostFunction {
 public:
  DecayCost(Grid grid, std::span<const double> x, Layout layout)
      : grid_(grid), x_(x), layout_(layout) {
    set_num_residuals(static_cast<int>(x.size()));
    mutable_parameter_block_sizes()->push_back(layout.size());
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const auto np = static_cast<std::size_t>(layout_.size());
    double* jac = (jacobians != nullptr) ? jacobians[0] : nullptr;
    bool finite = true;
    for_each_block(
        grid_, 0, x_.size(), parameters[0], layout_,
        jac != nullptr ? Need::kJacobian : Need::kModel,
        [&](std::size_t b0, Eigen::Index count, const BlockVector& model, const BlockMatrix& rows) {
          Eigen::Map<Eigen::VectorXd> r(residuals + b0, count);
          r = model - Eigen::Map<const Eigen::VectorXd>(x_.data() + b0, count);
          finite &= r.allFinite();
          if (jac != nullptr) {
            using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
            Eigen::Map<RowMajor>(jac + b0 * np, count, static_cast<Eigen::Index>(np)) = rows;
          }
        });
    // A step to a non-finite model is refused, so that the solver shortens it.
    return finite;
  }

 private:
  Grid grid_;
  std::span<const double> x_;
  Layout layout_;
};

// Linear least squares for the amplitudes and offset (and drift) with the modes' (w_n, zeta)
// held fixed; writes them into p and returns the residual sum of squares.
double solve_linear(const Grid& g, std::span<const double> x, const Layout& layout,
                    std::vector<double>& p) {
  const int nl = 2 * layout.modes + 1 + (layout.drift ? 1 : 0);
  Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(nl, nl);
  Eigen::VectorXd atb = Eigen::VectorXd::Zero(nl);
  double btb = 0.0;
  BlockMatrix a(kBlock, nl);
  // The linear columns are the model's gradient with respect to (a_m, b_m, c0, c1).
  for_each_block(
      g, 0, x.size(), p.data(), layout, Need::kBasis,
      [&](std::size_t b0, Eigen::Index count, const BlockVector&, const BlockMatrix& rows) {
        a.resize(count, nl);
        for (int m = 0; m < layout.modes; ++m) {
          a.col(2 * m) = rows.col(kPerMode * m + 2);
          a.col(2 * m + 1) = rows.col(kPerMode * m + 3);
        }
        a.rightCols(nl - 2 * layout.modes) = rows.rightCols(nl - 2 * layout.modes);
        const Eigen::Map<const Eigen::VectorXd> xb(x.data() + b0, count);
        add_gram(a, ata);
        for (Eigen::Index j = 0; j < nl; ++j) atb[j] += a.col(j).dot(xb);
        btb += xb.squaredNorm();
      });
  ata = ata.selfadjointView<Eigen::Lower>();
  // Equilibrate the columns before solving: ES has units of time, EC none.
  Eigen::VectorXd s = ata.diagonal().cwiseSqrt();
  for (int k = 0; k < nl; ++k) {
    if (!(s[k] > 0.0)) s[k] = 1.0;
  }
  const Eigen::MatrixXd as = s.cwiseInverse().asDiagonal() * ata * s.cwiseInverse().asDiagonal();
  const Eigen::VectorXd bs = s.cwiseInverse().asDiagonal() * atb;
  const Eigen::VectorXd cs = as.completeOrthogonalDecomposition().solve(bs);
  const Eigen::VectorXd c = s.cwiseInverse().asDiagonal() * cs;
  for (int m = 0; m < layout.modes; ++m) {
    p[kPerMode * m + 2] = c[2 * m];
    p[kPerMode * m + 3] = c[2 * m + 1];
  }
  p[layout.offset_index()] = c[2 * layout.modes];
  if (layout.drift) p[layout.offset_index() + 1] = c[2 * layout.modes + 1];
  return std::max(0.0, btb - c.dot(atb));
}

// Damped Gauss-Newton on all samples from p (ne: the normal equations at p), one streaming
// pass a trial, at most six steps: p and ne end at the last accepted point. Settled when the
// remaining step is below a hundredth of a standard error (its length in the metric J^T J,
// against the residual variance; no pass is spent to confirm it) or the cost stops falling.
struct GaussNewton {
  bool settled = false;
  int steps = 0;
};

GaussNewton gauss_newton(const Grid& grid, std::span<const double> x, const Layout& layout,
                         std::vector<double>& p, NormalEquations& ne) {
  const std::size_t n = x.size(), np = p.size();
  GaussNewton gn;
  for (int it = 0; it < 6; ++it) {
    const Eigen::VectorXd sc = ne.jtj.diagonal().cwiseSqrt().cwiseMax(1e-300);
    const Eigen::MatrixXd a =
        sc.cwiseInverse().asDiagonal() * ne.jtj * sc.cwiseInverse().asDiagonal();
    const Eigen::VectorXd step =
        -(sc.cwiseInverse().asDiagonal() * a.ldlt().solve(sc.cwiseInverse().asDiagonal() * ne.jtr));
    if (!step.allFinite()) return gn;
    const double s2 = ne.rss / static_cast<double>(n - np);
    if (step.dot(ne.jtj * step) <= 1e-4 * s2) {
      gn.settled = true;
      return gn;
    }
    double lambda = 1.0;
    bool accepted = false;
    for (int k = 0; k < 6 && !accepted; ++k, lambda *= 0.5) {
      std::vector<double> q = p;
      for (std::size_t j = 0; j < np; ++j) q[j] += lambda * step[static_cast<Eigen::Index>(j)];
      NormalEquations trial = accumulate(grid, x, layout, q);
      if (std::isfinite(trial.rss) && trial.rss <= ne.rss) {
        accepted = true;
        ++gn.steps;
        const bool small = (ne.rss - trial.rss) <= 1e-12 * ne.rss;
        p = std::move(q);
        ne = std::move(trial);
        if (small) {
          gn.settled = true;
          return gn;
        }
      }
    }
    if (!accepted) return gn;
  }
  return gn;
}

}  // namespace

double profile_rss(std::span<const double> time_s, std::span<const double> x,
                   double natural_frequency_hz, double damping_ratio, bool drift) {
  const Layout layout{1, drift};
  std::vector<double> p(static_cast<std::size_t>(layout.size()), 0.0);
  p[0] = std::log(kTwoPi * natural_frequency_hz);
  p[1] = std::log(damping_ratio);
  return solve_linear(make_grid(time_s), x, layout, p);
}

namespace {

// The fit's bounds: every mode within two decades of its start, zeta in [1e-8, 1e3]: the model
// is finite there, and a fit that runs into a bound is reported as such.
constexpr double kFrequencyRange = 100.0, kMinZeta = 1e-8, kMaxZeta = 1e3;

// The evenly strided subset Ceres works on for long records (its Jacobian would otherwise cost
// 8 P bytes a sample); it keeps >= 4 samples per period. Stride 1: no subset.
struct Subset {
  std::size_t stride = 1;
  std::vector<double> t, x;
};

Subset fit_subset(std::span<const double> time_s, std::span<const double> x, const Grid& grid,
                  const DecayFitOptions& options) {
  const std::size_t n = x.size();
  Subset s;
  if (n > kDirectFitSamples && !options.gauss_newton_only) {
    const double fs = static_cast<double>(n - 1) / std::max(grid.tau(n - 1), 1e-300);
    double f_max = options.initial.natural_frequency_hz;
    for (const auto& g : options.extra_modes) f_max = std::max(f_max, g.natural_frequency_hz);
    const auto alias_limit = static_cast<std::size_t>(std::max(1.0, std::floor(fs / (4.0 * f_max))));
    s.stride = std::min((n + kDirectFitSamples - 1) / kDirectFitSamples, alias_limit);
  }
  if (s.stride > 1) {
    s.t.reserve(n / s.stride + 1);
    s.x.reserve(n / s.stride + 1);
    for (std::size_t i = 0; i < n; i += s.stride) {
      s.t.push_back(time_s[i]);
      s.x.push_back(x[i]);
    }
  }
  return s;
}

// Ceres' Levenberg-Marquardt on (the subset of) the record from p; returns 2 x its final cost.
double ceres_fit(const Grid& grid_fit, std::span<const double> x_fit, const Layout& layout,
                 std::size_t stride, const DecayFitOptions& options, std::vector<double>& p,
                 DecayFitResult& r) {
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  problem.AddResidualBlock(new DecayCost(grid_fit, x_fit, layout), nullptr, p.data());
  for (int m = 0; m < layout.modes; ++m) {
    const int b = kPerMode * m;
    problem.SetParameterLowerBound(p.data(), b, p[static_cast<std::size_t>(b)] - std::log(kFrequencyRange));
    problem.SetParameterUpperBound(p.data(), b, p[static_cast<std::size_t>(b)] + std::log(kFrequencyRange));
    problem.SetParameterLowerBound(p.data(), b + 1, std::log(kMinZeta));
    problem.SetParameterUpperBound(p.data(), b + 1, std::log(kMaxZeta));
  }
  detail::SolverSettings so;
  // The LM step from the normal equations of a few Jacobi-scaled columns (kept well
  // conditioned by the damping), cheaper than a QR of the N x P Jacobian (about 0.1 ms of a
  // 1 ms fit on 4096 samples); the optimum is the cost's, not the linear solver's.
  so.linear_solver = ceres::DENSE_NORMAL_CHOLESKY;
  so.max_iterations = options.max_iterations;
  // With bounds, Ceres by default follows every trust-region step with a projected line
  // search, which costs one more Jacobian a step; the bounds above are far from the optimum
  // (and the box projection of the step still holds them), so the step is taken as it is.
  so.max_line_search_iterations = 0;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-14;
  if (stride > 1) {
    // The subset's optimum is only the start of the polish on all samples: a few iterations do.
    so.function_tolerance = std::max(so.function_tolerance, 1e-9);
    so.parameter_tolerance = 1e-9;
  }
  const ceres::Solver::Summary summary = detail::solve(problem, so);
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.termination = summary.message;
  r.iterations = static_cast<int>(summary.iterations.size()) - 1;
  return 2.0 * summary.final_cost;
}

// Standard errors: ceres::Covariance of the linearised problem compressed to P residuals
// R (p - p_hat) with R^T R = J^T J (R = Lambda^1/2 V^T from J^T J's eigenvectors): the same
// pseudo-inverse (J^T J)^+ as the full Jacobian's (its singular values are R's), at O(P^3)
// instead of an SVD of the N x P Jacobian. NaN (and covariance_ok false) where it fails.
std::vector<double> compressed_covariance(const NormalEquations& ne, const std::vector<double>& p,
                                          DecayFitResult& r) {
  const std::size_t np = p.size();
  std::vector<double> cov(np * np, std::numeric_limits<double>::quiet_NaN());
  if (!ne.jtj.allFinite()) return cov;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(ne.jtj);
  if (eig.info() != Eigen::Success) return cov;
  const Eigen::MatrixXd root =
      eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
  std::vector<double> p_hat = p;
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem compressed(po);
  compressed.AddResidualBlock(new CompressedCost(root, p_hat), nullptr, p_hat.data());
  // Pseudo-inverse: a nuisance direction that is not identified.
  ceres::Covariance covariance(detail::covariance_options(-1));
  std::vector<std::pair<const double*, const double*>> blocks{{p_hat.data(), p_hat.data()}};
  if (detail::compute_covariance(covariance, blocks, compressed)) {
    covariance.GetCovarianceBlock(p_hat.data(), p_hat.data(), cov.data());
    r.covariance_ok = true;
  }
  return cov;
}

// The fitted modes, offset and drift with their standard errors (covariance `cov` of the
// parameters times the residual variance s2).
void fitted_parameters(const std::vector<double>& p, const std::vector<double>& cov, double s2,
                       const Layout& layout, DecayFitResult& r) {
  const std::size_t np = p.size();
  auto mode_fit = [&](int m) {
    const auto base = static_cast<std::size_t>(kPerMode * m);
    ModeFit f;
    const double wn = std::exp(p[base]), z = std::exp(p[base + 1]);
    f.natural_frequency_hz = wn / kTwoPi;
    f.damping_ratio = z;
    f.initial_displacement = p[base + 2];
    f.initial_velocity = p[base + 3] - z * wn * p[base + 2];
    const double vf = cov[base * np + base] * s2, vz = cov[(base + 1) * np + base + 1] * s2;
    f.natural_frequency_hz_std = r.covariance_ok && vf >= 0 ? f.natural_frequency_hz * std::sqrt(vf) : std::numeric_limits<double>::quiet_NaN();
    f.damping_ratio_std = r.covariance_ok && vz >= 0 ? z * std::sqrt(vz) : std::numeric_limits<double>::quiet_NaN();
    return f;
  };
  r.mode = mode_fit(0);
  for (int m = 1; m < layout.modes; ++m) r.extra_modes.push_back(mode_fit(m));
  if (r.covariance_ok) {
    const double c01 = cov[1], c00 = cov[0], c11 = cov[np + 1];
    r.correlation_fn_zeta = c00 > 0 && c11 > 0 ? c01 / std::sqrt(c00 * c11) : 0.0;
  }
  r.offset = p[static_cast<std::size_t>(layout.offset_index())];
  if (layout.drift) r.drift_per_s = p[static_cast<std::size_t>(layout.offset_index() + 1)];
}

// The fit's checks: enough samples, positive finite starts.
Expected<void> check_decay_fit(std::span<const double> time_s, std::size_t n, std::size_t np,
                               const DecayFitOptions& options) {
  if (time_s.size() != n || n < np + 3) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "too few samples for the free-decay fit (" + std::to_string(n) + ")");
  }
  auto valid_guess = [](const ModeGuess& g) {
    return g.natural_frequency_hz > 0.0 && g.damping_ratio > 0.0 &&
           std::isfinite(g.natural_frequency_hz) && std::isfinite(g.damping_ratio);
  };
  if (!valid_guess(options.initial)) {
    return make_error(ErrorCode::kInvalidArgument, "the fit needs a positive initial f_n and zeta");
  }
  for (const auto& g : options.extra_modes) {
    if (!valid_guess(g)) return make_error(ErrorCode::kInvalidArgument, "bad extra-mode guess");
  }
  return {};
}

}  // namespace

Expected<DecayFitResult> fit_free_decay(std::span<const double> time_s, std::span<const double> x,
                                        const DecayFitOptions& options) {
  const std::size_t n = x.size();
  const Layout layout{1 + static_cast<int>(options.extra_modes.size()), options.fit_drift};
  const auto np = static_cast<std::size_t>(layout.size());
  if (Expected<void> ok = check_decay_fit(time_s, n, np, options); !ok) {
    return std::unexpected(ok.error());
  }
  DecayFitResult r;
  r.start_time_s = time_s[0];
  const Grid grid = make_grid(time_s);
  std::vector<double> p(np, 0.0);
  for (int m = 0; m < layout.modes; ++m) {
    const ModeGuess& g = m == 0 ? options.initial : options.extra_modes[static_cast<std::size_t>(m - 1)];
    p[kPerMode * m] = std::log(kTwoPi * g.natural_frequency_hz);
    p[kPerMode * m + 1] = std::log(g.damping_ratio);
  }
  // Long records: Ceres works on an evenly strided subset, then Gauss-Newton steps on the whole
  // record, one streaming pass each, polish the estimate to the full-data optimum.
  const Subset sub = fit_subset(time_s, x, grid, options);
  const std::size_t stride = sub.stride;
  Grid grid_fit = grid;
  if (stride > 1) grid_fit = Grid{sub.t, grid.dt * static_cast<double>(stride)};
  const std::span<const double> x_fit = stride > 1 ? std::span<const double>(sub.x) : x;
  solve_linear(grid_fit, x_fit, layout, p);
  r.residuals = n;
  r.parameters = np;
  double rss = 0.0;
  if (!options.gauss_newton_only) rss = ceres_fit(grid_fit, x_fit, layout, stride, options, p, r);
  // The normal equations on all samples at p: the polish's start, and the standard errors.
  NormalEquations ne = accumulate(grid, x, layout, p);
  if (options.gauss_newton_only) {
    const GaussNewton gn = gauss_newton(grid, x, layout, p, ne);
    rss = ne.rss;
    r.converged = gn.settled;
    r.iterations = gn.steps;
    r.termination = "Gauss-Newton from the start on all " + std::to_string(n) + " samples: " +
                    (gn.settled ? "the remaining step is below 1 % of a standard error."
                                : "not settled in " + std::to_string(gn.steps) + " steps.");
  } else if (stride > 1) {
    gauss_newton(grid, x, layout, p, ne);
    rss = ne.rss;
    r.termination += " Then Gauss-Newton on all " + std::to_string(n) +
                     " samples (Ceres fitted every " + std::to_string(stride) + "th).";
  }
  const std::vector<double> cov = compressed_covariance(ne, p, r);
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(n);
  double sst = 0.0;
  for (double v : x) sst += (v - mean) * (v - mean);
  const double dof = static_cast<double>(n - np);
  const detail::QualityNumbers q = detail::quality_numbers(rss, sst, dof, 0.0);
  r.r_squared = q.r_squared;
  r.nrmse = q.nrmse;
  r.residual_rms = q.residual_rms;
  // The variance scale: (J^T J)^-1 times the residual variance RSS / (N - p).
  fitted_parameters(p, cov, rss / dof, layout, r);
  return r;
}

std::vector<double> evaluate_free_decay(const DecayFitResult& fit, std::span<const double> time_s) {
  std::vector<double> y(time_s.size());
  const Grid grid = make_grid(time_s);
  if (grid.dt > 0.0 && time_s.front() == fit.start_time_s) {
    // The fit's own parameters (ln w_n, ln zeta, a = d0, b = v0 + zeta w_n d0; c0, c1).
    const Layout layout{1 + static_cast<int>(fit.extra_modes.size()), fit.drift_per_s != 0.0};
    std::vector<double> p(static_cast<std::size_t>(layout.size()), 0.0);
    auto put = [&](int m, const ModeFit& f) {
      const double wn = kTwoPi * f.natural_frequency_hz;
      p[kPerMode * m] = std::log(wn);
      p[kPerMode * m + 1] = std::log(f.damping_ratio);
      p[kPerMode * m + 2] = f.initial_displacement;
      p[kPerMode * m + 3] = f.initial_velocity + f.damping_ratio * wn * f.initial_displacement;
    };
    put(0, fit.mode);
    for (std::size_t k = 0; k < fit.extra_modes.size(); ++k)
      put(static_cast<int>(k + 1), fit.extra_modes[k]);
    p[static_cast<std::size_t>(layout.offset_index())] = fit.offset;
    if (layout.drift) p[static_cast<std::size_t>(layout.offset_index() + 1)] = fit.drift_per_s;
    const bool finite = std::all_of(p.begin(), p.end(), [](double v) { return std::isfinite(v); });
    if (finite) {
      for_each_block(
          grid, 0, y.size(), p.data(), layout, Need::kModel,
          [&](std::size_t b0, Eigen::Index count, const BlockVector& model, const BlockMatrix&) {
            Eigen::Map<Eigen::VectorXd>(y.data() + b0, count) = model;
          });
      return y;
    }
  }
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double t = time_s[i] - fit.start_time_s;
    double v = fit.offset + fit.drift_per_s * t;
    auto add = [&](const ModeFit& m) {
      v += free_response(t, m.natural_frequency_hz, m.damping_ratio, m.initial_displacement,
                         m.initial_velocity);
    };
    add(fit.mode);
    for (const auto& m : fit.extra_modes) add(m);
    y[i] = v;
  }
  return y;
}

}  // namespace sdofid
