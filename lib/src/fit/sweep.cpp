// Swept-sine records: FRF estimation with FFTW3 and the time-domain fit of the oscillator driven by
// the measured input (THEORY.md sections 1 and 4).
#include "sdofid/fit/sweep.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <memory>
#include <new>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <utility>

#include "fit/ceres_support.hpp"
#include "dsp/fft.hpp"
#include "dsp/median.hpp"

namespace sdofid {

std::string_view to_string(FrfEstimator estimator) noexcept {
  switch (estimator) {
    case FrfEstimator::kH1:
      return "H1";
    case FrfEstimator::kH2:
      return "H2";
    case FrfEstimator::kAuto:
      return "auto";
  }
  return "?";
}

std::string_view to_string(SpectralWindow window) noexcept {
  switch (window) {
    case SpectralWindow::kRectangular:
      return "rectangular";
    case SpectralWindow::kHann:
      return "Hann";
  }
  return "?";
}

namespace {

using cplx = std::complex<double>;

std::string format_number(double v, int digits = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

bool all_finite(std::span<const double> x) {
  return std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); });
}

bool is_constant(std::span<const double> x) {
  if (x.empty()) return true;
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  const double scale = std::max(std::abs(*lo), std::abs(*hi));
  return *hi - *lo <= 1e-12 * scale || *hi == *lo;
}

// Running mean over 2 m + 1 lines (fewer at the ends).
template <class T>
std::vector<T> smooth(const std::vector<T>& v, std::size_t m) {
  if (m == 0 || v.empty()) return v;
  std::vector<T> out(v.size());
  std::vector<T> prefix(v.size() + 1, T{});
  for (std::size_t i = 0; i < v.size(); ++i) prefix[i + 1] = prefix[i] + v[i];
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::size_t lo = i >= m ? i - m : 0;
    const std::size_t hi = std::min(v.size() - 1, i + m);
    out[i] = (prefix[hi + 1] - prefix[lo]) / static_cast<double>(hi - lo + 1);
  }
  return out;
}

// One block: the coherence at each line of [lo, hi] from the residual of Y against a locally linear
// H over the 2 m + 1 lines around it (weighted least squares Y_j = (a + b (j - k)) X_j): gamma^2 =
// 1 - n / (n - 2) sum |Y_j - H_j X_j|^2 / sum |Y_j|^2, which is S / (S + N) for output noise N and
// is not lowered by H's own variation across the lines, as plain line averaging of the spectra
// would be near a sharp resonance.
std::vector<double> local_coherence(const std::vector<cplx>& x, const std::vector<cplx>& y,
                                    std::size_t lo, std::size_t hi, std::size_t m) {
  std::vector<double> out;
  const std::size_t lines = x.size();
  for (std::size_t k = lo; k <= hi; ++k) {
    const std::size_t j0 = std::max<std::size_t>(1, k >= m ? k - m : 0);
    const std::size_t j1 = std::min(lines - 1, k + m);
    double s0 = 0, s1 = 0, s2 = 0, syy = 0;
    cplx t0 = 0, t1 = 0;
    for (std::size_t j = j0; j <= j1; ++j) {
      const double d = static_cast<double>(j) - static_cast<double>(k), p = std::norm(x[j]);
      s0 += p;
      s1 += p * d;
      s2 += p * d * d;
      t0 += std::conj(x[j]) * y[j];
      t1 += std::conj(x[j]) * y[j] * d;
      syy += std::norm(y[j]);
    }
    const double nn = static_cast<double>(j1 - j0 + 1);
    const double det = s0 * s2 - s1 * s1;
    if (nn < 3 || !(syy > 0.0) || !(det > 1e-12 * s0 * s2)) {
      out.push_back(0.0);
      continue;
    }
    const cplx a = (s2 * t0 - s1 * t1) / det, b = (s0 * t1 - s1 * t0) / det;
    double rss = 0;
    for (std::size_t j = j0; j <= j1; ++j) {
      const double d = static_cast<double>(j) - static_cast<double>(k);
      rss += std::norm(y[j] - (a + b * d) * x[j]);
    }
    out.push_back(std::clamp(1.0 - rss / syy * nn / (nn - 2.0), 0.0, 1.0));
  }
  return out;
}

// The number of samples of an input/output pair, which must match sample for sample.
Expected<std::size_t> common_length(std::span<const double> input, std::span<const double> output) {
  if (output.size() != input.size()) {
    return make_error(ErrorCode::kInvalidArgument, "input and output have different lengths (" +
                                                       std::to_string(input.size()) + " and " +
                                                       std::to_string(output.size()) + " samples)");
  }
  return input.size();
}

// Tuning constants of the FRF estimate.
constexpr std::size_t kMinFrfSamples = 16;        // the shortest record / Welch segment
constexpr double kMaxOverlap = 0.95;              // Welch overlap beyond this repeats the data
constexpr std::size_t kBandSmoothingDivisor = 400;  // the excited band's input power: ~0.5 %
                                                    // of the lines (1 / 400 each side)
constexpr std::size_t kMinExcitedLines = 4;       // fewer excited lines: not a sweep
// The noise floors are read outside 0.8 .. 1.25 x the excited band's edges (a guard of the same
// ratio, 1 / 0.8, either side, for the input's roll-off there), from at least 8 lines.
constexpr double kFloorGuardLow = 0.8, kFloorGuardHigh = 1.25;
constexpr std::size_t kMinFloorLines = 8;

// The checks of estimate_frf's inputs and options; the record length.
Expected<std::size_t> checked_length(std::span<const double> input, std::span<const double> output,
                                     double sample_rate_hz, const FrfEstimateOptions& options) {
  const auto length = common_length(input, output);
  if (!length) return std::unexpected(length.error());
  const std::size_t n = *length;
  if (n < kMinFrfSamples) {
    return make_error(ErrorCode::kInvalidArgument,
                      "too few samples for an FRF estimate (" + std::to_string(n) + ", need 16)");
  }
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) {
    return make_error(ErrorCode::kInvalidArgument, "the sample rate must be positive and finite");
  }
  if (!all_finite(input) || !all_finite(output)) {
    return make_error(ErrorCode::kInvalidArgument, "the input or output holds a non-finite value");
  }
  if (is_constant(input)) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the input channel is constant: nothing excited");
  }
  if (is_constant(output)) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the output channel is constant: no response to identify");
  }
  const bool whole = options.segment_length == 0;
  const std::size_t seg = whole ? n : options.segment_length;
  if (!whole && (seg < kMinFrfSamples || seg > n)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the Welch segment length must be between 16 and the record length (" +
                          std::to_string(n) + ")");
  }
  if (!(options.overlap >= 0.0 && options.overlap <= kMaxOverlap)) {
    return make_error(ErrorCode::kInvalidArgument, "the segment overlap must be in [0, 0.95]");
  }
  if (options.smoothing_lines % 2 == 0 || options.coherence_lines % 2 == 0 ||
      options.coherence_lines < 3) {
    return make_error(ErrorCode::kInvalidArgument,
                      "smoothing_lines must be odd and coherence_lines odd and at least 3");
  }
  if (!(options.excited_band_db > 0.0)) {
    return make_error(ErrorCode::kInvalidArgument, "excited_band_db must be positive");
  }
  return n;
}

// The auto and cross spectra summed over the segments (one: the whole record), and the last
// segment's transforms (the whole record's, for the local coherence).
struct RawSpectra {
  std::vector<double> sxx, syy;
  std::vector<cplx> sxy;
  std::vector<cplx> xk, yk;
  std::size_t segments = 0;
};

Expected<RawSpectra> raw_spectra(std::span<const double> input, std::span<const double> output,
                                 const FrfEstimate& est, bool whole, double overlap) {
  const std::size_t n = input.size(), seg = est.segment_length, lines = seg / 2 + 1;
  // Means removed (the DC line is not used, but it leaks into the first lines otherwise).
  const double mx = std::accumulate(input.begin(), input.end(), 0.0) / static_cast<double>(n);
  const double my = std::accumulate(output.begin(), output.end(), 0.0) / static_cast<double>(n);
  std::vector<double> window(seg, 1.0);
  if (est.window == SpectralWindow::kHann) {
    for (std::size_t i = 0; i < seg; ++i) {
      const double s =
          std::sin(std::numbers::pi * static_cast<double>(i) / static_cast<double>(seg));
      window[i] = s * s;
    }
  }
  RawSpectra r;
  r.sxx.assign(lines, 0.0);
  r.syy.assign(lines, 0.0);
  r.sxy.assign(lines, 0.0);
  std::optional<detail::RealFft> fft;
  try {
    fft.emplace(seg);
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::kInternal,
                      "not enough memory for a transform of " + std::to_string(seg) + " points");
  }
  double* in = fft->real();
  const auto transform = [&](std::vector<cplx>& out) {
    fft->forward();
    out.assign(fft->spectrum(), fft->spectrum() + lines);
  };
  const std::size_t step =
      whole ? n
            : std::max<std::size_t>(1, seg - static_cast<std::size_t>(std::llround(overlap * seg)));
  for (std::size_t start = 0; start + seg <= n; start += step) {
    for (std::size_t i = 0; i < seg; ++i) in[i] = (input[start + i] - mx) * window[i];
    transform(r.xk);
    for (std::size_t i = 0; i < seg; ++i) in[i] = (output[start + i] - my) * window[i];
    transform(r.yk);
    for (std::size_t k = 0; k < lines; ++k) {
      r.sxx[k] += std::norm(r.xk[k]);
      r.syy[k] += std::norm(r.yk[k]);
      r.sxy[k] += std::conj(r.xk[k]) * r.yk[k];
    }
    ++r.segments;
    if (whole) break;
  }
  return r;
}

// The excited band's lines [lo, hi]: the input power (smoothed over ~0.5 % of the lines) within
// excited_band_db of its maximum; DC excluded.
std::pair<std::size_t, std::size_t> excited_lines(const std::vector<double>& sxx_band,
                                                  double excited_band_db) {
  const std::size_t lines = sxx_band.size();
  std::size_t kmax = 1;
  for (std::size_t k = 1; k < lines; ++k) {
    if (sxx_band[k] > sxx_band[kmax]) kmax = k;
  }
  const double threshold = sxx_band[kmax] * std::pow(10.0, -excited_band_db / 10.0);
  std::size_t lo = kmax, hi = kmax;
  for (std::size_t k = 1; k < lines; ++k) {
    if (sxx_band[k] >= threshold) {
      lo = std::min(lo, k);
      hi = std::max(hi, k);
    }
  }
  return {lo, hi};
}

// The estimator's description, for reports.
std::string frf_description(const FrfEstimate& est, const FrfEstimateOptions& options,
                            bool identical, bool one_block) {
  const std::size_t seg = est.segment_length;
  std::string d;
  if (identical) {
    d = "H1 = H2 = Y/X, one transform of the whole record";
  } else {
    d = std::string(to_string(est.estimator)) +
        (est.estimator == FrfEstimator::kH1 ? " = S_xy/S_xx" : " = S_yy/S_yx");
    d += one_block
             ? ", whole record, spectra averaged over " + std::to_string(options.smoothing_lines) +
                   " lines"
             : ", Welch: " + std::to_string(est.segments) + " segments of " + std::to_string(seg) +
                   " samples, " + format_number(100.0 * est.overlap, 3) + " % overlap";
    if (options.estimator == FrfEstimator::kAuto) d += " (auto: the less noise-biased)";
  }
  d += ", " + std::string(to_string(est.window)) + " window, " + std::to_string(seg) +
       " samples, resolution " + format_number(est.frequency_resolution_hz) + " Hz";
  d += one_block ? "; coherence from a locally linear H over " +
                       std::to_string(options.coherence_lines) + " lines"
                 : "";
  d += "; excited band " + format_number(est.excited_band.low_hz) + "-" +
       format_number(est.excited_band.high_hz) + " Hz (input within " +
       format_number(options.excited_band_db, 3) + " dB of its maximum)";
  return d;
}

// H1 or H2 (kAuto: the less noise-biased), from the noise floors outside the excited band (with
// a guard) and the bias each estimator has at the line of the largest |H1|:
// H1 -> H / (1 + N_x/S_xx), H2 -> H (1 + N_y/S_yy).
template <class H1>
void choose_estimator(const RawSpectra& raw, const std::vector<double>& sxx_c,
                      const std::vector<double>& syy_c, std::size_t lo, std::size_t hi,
                      const H1& h1_at, bool identical, FrfEstimator asked, FrfEstimate& est) {
  const std::size_t lines = raw.sxx.size();
  std::vector<double> floor_x, floor_y;
  for (std::size_t k = 1; k < lines; ++k) {
    if (static_cast<double>(k) < kFloorGuardLow * static_cast<double>(lo) ||
        static_cast<double>(k) > kFloorGuardHigh * static_cast<double>(hi)) {
      floor_x.push_back(raw.sxx[k]);
      floor_y.push_back(raw.syy[k]);
    }
  }
  std::size_t kpeak = lo;
  for (std::size_t k = lo; k <= hi; ++k) {
    if (std::abs(h1_at(k)) > std::abs(h1_at(kpeak))) kpeak = k;
  }
  if (floor_x.size() >= kMinFloorLines) {
    est.input_noise_ratio = detail::median(floor_x) / sxx_c[kpeak];
    est.output_noise_ratio = detail::median(floor_y) / syy_c[kpeak];
  }
  switch (asked) {
    case FrfEstimator::kH1:
      est.estimator = FrfEstimator::kH1;
      break;
    case FrfEstimator::kH2:
      est.estimator = FrfEstimator::kH2;
      break;
    case FrfEstimator::kAuto:
      est.estimator = !identical && std::isfinite(est.input_noise_ratio) &&
                              est.output_noise_ratio < est.input_noise_ratio
                          ? FrfEstimator::kH2
                          : FrfEstimator::kH1;
      break;
  }
}

}  // namespace

Expected<FrfEstimate> estimate_frf(std::span<const double> input, std::span<const double> output,
                                   double sample_rate_hz, const FrfEstimateOptions& options) {
  const Expected<std::size_t> length = checked_length(input, output, sample_rate_hz, options);
  if (!length) return std::unexpected(length.error());
  const std::size_t n = *length;
  const bool whole = options.segment_length == 0;
  const std::size_t seg = whole ? n : options.segment_length;
  FrfEstimate est;
  est.window =
      options.window.value_or(whole ? SpectralWindow::kRectangular : SpectralWindow::kHann);
  est.segment_length = seg;
  est.overlap = whole ? 0.0 : options.overlap;
  est.frequency_resolution_hz = sample_rate_hz / static_cast<double>(seg);
  Expected<RawSpectra> raw = raw_spectra(input.first(n), output.first(n), est, whole, options.overlap);
  if (!raw) return std::unexpected(raw.error());
  est.segments = raw->segments;
  const std::size_t lines = seg / 2 + 1;

  // Spectra for H and for coherence: segment averages, or (one block) line averages.
  const bool one_block = est.segments == 1;
  const std::size_t m_h = one_block ? (options.smoothing_lines - 1) / 2 : 0;
  const std::size_t m_c = one_block ? (options.coherence_lines - 1) / 2 : 0;
  const auto sxx_h = smooth(raw->sxx, m_h), syy_h = smooth(raw->syy, m_h);
  const auto sxy_h = smooth(raw->sxy, m_h);
  const auto sxx_c = smooth(raw->sxx, m_c), syy_c = smooth(raw->syy, m_c);
  const auto sxx_band = smooth(raw->sxx, std::max<std::size_t>(1, lines / kBandSmoothingDivisor));
  const auto [lo, hi] = excited_lines(sxx_band, options.excited_band_db);
  if (hi - lo + 1 < kMinExcitedLines) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the input excites fewer than 4 spectral lines: not a sweep");
  }
  auto h1_at = [&](std::size_t k) { return sxx_h[k] > 0.0 ? sxy_h[k] / sxx_h[k] : cplx(0.0); };
  auto h2_at = [&](std::size_t k) {
    return std::abs(sxy_h[k]) > 0.0 ? syy_h[k] / std::conj(sxy_h[k]) : cplx(0.0);
  };
  const bool identical = one_block && m_h == 0;  // H1 = H2 = Y / X
  choose_estimator(*raw, sxx_c, syy_c, lo, hi, h1_at, identical, options.estimator, est);

  est.excited_band = {static_cast<double>(lo) * est.frequency_resolution_hz,
                      static_cast<double>(hi) * est.frequency_resolution_hz};
  FrfRecord& frf = est.frf;
  frf.has_phase = true;
  for (std::size_t k = lo; k <= hi; ++k) {
    frf.frequency_hz.push_back(static_cast<double>(k) * est.frequency_resolution_hz);
    frf.response.push_back(est.estimator == FrfEstimator::kH2 ? h2_at(k) : h1_at(k));
    est.input_power.push_back(sxx_band[k]);
    if (!one_block) {
      const double den = raw->sxx[k] * raw->syy[k];
      frf.coherence.push_back(den > 0.0 ? std::clamp(std::norm(raw->sxy[k]) / den, 0.0, 1.0) : 0.0);
    }
  }
  if (one_block) frf.coherence = local_coherence(raw->xk, raw->yk, lo, hi, m_c);
  est.description = frf_description(est, options, identical, one_block);
  return est;
}

// ---------------------------------------------------------------------------------------
// Time-domain model.

bool has_time_domain_model(FrfModel model) noexcept {
  return model != FrfModel::kTransmittedForce;
}

namespace {

// y = g (c0 q + c1 q' + d u), and the derivatives of c0, c1 with respect to (w_n, zeta).
struct OutputMap {
  double c0 = 0.0, c1 = 0.0, d = 0.0;
  double dc0_dw = 0.0, dc0_dz = 0.0, dc1_dw = 0.0, dc1_dz = 0.0;
};

// THEORY.md section 4 shapes as b2 s^2 + b1 s + b0 over D(s) = s^2 + 2 zeta w s + w^2, split into d
// = b2 and c1 s + c0 = (b1 - 2 zeta w b2) s + (b0 - w^2 b2).
std::optional<OutputMap> output_map(FrfModel model, double w, double z) {
  OutputMap m;
  switch (model) {
    case FrfModel::kReceptance:
    case FrfModel::kAccelerometer:  // w^2 / D
      m.c0 = w * w;
      m.dc0_dw = 2 * w;
      return m;
    case FrfModel::kMobility:  // w s / D
      m.c1 = w;
      m.dc1_dw = 1.0;
      return m;
    case FrfModel::kAccelerance:  // s^2 / D = 1 - (2 zeta w s + w^2) / D
      m.d = 1.0;
      m.c1 = -2 * z * w;
      m.dc1_dw = -2 * z;
      m.dc1_dz = -2 * w;
      m.c0 = -w * w;
      m.dc0_dw = -2 * w;
      return m;
    case FrfModel::kBaseRelative:
    case FrfModel::kEccentricMass:
    case FrfModel::kSeismometer:  // -s^2 / D = -1 + (2 zeta w s + w^2) / D
      m.d = -1.0;
      m.c1 = 2 * z * w;
      m.dc1_dw = 2 * z;
      m.dc1_dz = 2 * w;
      m.c0 = w * w;
      m.dc0_dw = 2 * w;
      return m;
    case FrfModel::kTransmissibility:  // (w^2 + 2 zeta w s) / D
      m.c1 = 2 * z * w;
      m.dc1_dw = 2 * z;
      m.dc1_dz = 2 * w;
      m.c0 = w * w;
      m.dc0_dw = 2 * w;
      return m;
    case FrfModel::kTransmittedForce:
      return std::nullopt;
  }
  return std::nullopt;
}

// Exact FOH discretisation z[k+1] = Phi z[k] + G0 u[k] + G1 u[k+1] and, optionally, the derivatives
// of Phi, G0, G1 with respect to w_n (index 0) and zeta (index 1).
struct Discrete {
  Eigen::Matrix2d phi;
  Eigen::Vector2d g0, g1;
  std::array<Eigen::Matrix2d, 2> dphi;
  std::array<Eigen::Vector2d, 2> dg0, dg1;
};

Discrete discretise(double w, double z, double h, bool derivatives) {
  // Augmented state [q, q', u, u'] with u' = (u[k+1] - u[k]) / h constant over the step.
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 1) = 1.0;
  m(1, 0) = -w * w;
  m(1, 1) = -2.0 * z * w;
  m(1, 2) = 1.0;
  m(2, 3) = 1.0;
  const Eigen::Matrix4d mh = m * h;
  Discrete out;
  auto split = [h](const Eigen::Matrix4d& e, Eigen::Matrix2d& phi, Eigen::Vector2d& g0,
                   Eigen::Vector2d& g1) {
    phi = e.block<2, 2>(0, 0);
    const Eigen::Vector2d f1 = e.block<2, 1>(0, 2), f2 = e.block<2, 1>(0, 3);
    g0 = f1 - f2 / h;
    g1 = f2 / h;
  };
  const Eigen::Matrix4d e = mh.exp();
  split(e, out.phi, out.g0, out.g1);
  if (derivatives) {
    for (int p = 0; p < 2; ++p) {
      Eigen::Matrix4d dm = Eigen::Matrix4d::Zero();
      if (p == 0) {
        dm(1, 0) = -2.0 * w;
        dm(1, 1) = -2.0 * z;
      } else {
        dm(1, 1) = -2.0 * w;
      }
      // d exp(M h) / dp is the upper-right block of exp([[M, dM], [0, M]] h).
      Eigen::Matrix<double, 8, 8> big = Eigen::Matrix<double, 8, 8>::Zero();
      big.block<4, 4>(0, 0) = mh;
      big.block<4, 4>(4, 4) = mh;
      big.block<4, 4>(0, 4) = dm * h;
      const Eigen::Matrix<double, 8, 8> eb = big.exp();
      split(eb.block<4, 4>(0, 4), out.dphi[static_cast<std::size_t>(p)],
            out.dg0[static_cast<std::size_t>(p)], out.dg1[static_cast<std::size_t>(p)]);
    }
  }
  return out;
}

// Full parameter vector: w_n (rad/s), zeta, gain, offset, q0, q0'.
constexpr int kW = 0, kZeta = 1, kGain = 2, kOffset = 3, kQ0 = 4, kV0 = 5, kAll = 6;
using Params = std::array<double, kAll>;

// The input as the model sees it: `state` drives q (linear between samples), `feed` is the sampled
// input of the feedthrough term d u.
struct Drive {
  std::span<const double> state;
  std::span<const double> feed;
};

// The samples that, interpolated linearly, represent the input (see InputInterpolation): for
// kSmooth the 5-tap pre-filter [1/90, -23/180, 37/30, -23/180, 1/90] (3-tap [-1/12, 7/6, -1/12]
// next to the ends, the end samples kept).
std::vector<double> state_input(std::span<const double> u, InputInterpolation interpolation) {
  std::vector<double> v(u.begin(), u.end());
  const std::size_t n = u.size();
  if (interpolation == InputInterpolation::kLinear || n < 3) return v;
  for (std::size_t k = 1; k + 1 < n; ++k) {
    if (k >= 2 && k + 2 < n) {
      v[k] =
          37.0 / 30.0 * u[k] - 23.0 / 180.0 * (u[k - 1] + u[k + 1]) + (u[k - 2] + u[k + 2]) / 90.0;
    } else {
      v[k] = 7.0 / 6.0 * u[k] - (u[k - 1] + u[k + 1]) / 12.0;
    }
  }
  return v;
}

// Runs the model; with `jac` (N x 6, row-major) the derivatives of y with respect to all six
// parameters. Returns false on a non-finite value.
bool simulate(const Drive& drive, double h, FrfModel model, const Params& p, std::vector<double>& y,
              double* jac) {
  const std::span<const double> u = drive.state, uf = drive.feed;
  const auto om = output_map(model, p[kW], p[kZeta]);
  if (!om) return false;
  const Discrete dsc = discretise(p[kW], p[kZeta], h, jac != nullptr);
  const std::size_t n = u.size();
  y.resize(n);
  Eigen::Vector2d z(p[kQ0], p[kV0]);
  Eigen::Vector2d sw = Eigen::Vector2d::Zero(), sz = Eigen::Vector2d::Zero();
  Eigen::Matrix2d pk = Eigen::Matrix2d::Identity();  // Phi^k = dz[k] / dz[0]
  const double g = p[kGain];
  for (std::size_t k = 0; k < n; ++k) {
    const double shape = om->c0 * z(0) + om->c1 * z(1) + om->d * uf[k];
    y[k] = g * shape + p[kOffset];
    if (jac != nullptr) {
      double* row = jac + k * kAll;
      row[kW] = g * (om->dc0_dw * z(0) + om->dc1_dw * z(1) + om->c0 * sw(0) + om->c1 * sw(1));
      row[kZeta] = g * (om->dc0_dz * z(0) + om->dc1_dz * z(1) + om->c0 * sz(0) + om->c1 * sz(1));
      row[kGain] = shape;
      row[kOffset] = 1.0;
      row[kQ0] = g * (om->c0 * pk(0, 0) + om->c1 * pk(1, 0));
      row[kV0] = g * (om->c0 * pk(0, 1) + om->c1 * pk(1, 1));
    }
    if (k + 1 < n) {
      const double u0 = u[k], u1 = u[k + 1];
      if (jac != nullptr) {
        sw = dsc.phi * sw + dsc.dphi[0] * z + dsc.dg0[0] * u0 + dsc.dg1[0] * u1;
        sz = dsc.phi * sz + dsc.dphi[1] * z + dsc.dg0[1] * u0 + dsc.dg1[1] * u1;
        pk = dsc.phi * pk;
      }
      z = dsc.phi * z + dsc.g0 * u0 + dsc.g1 * u1;
    }
  }
  return std::isfinite(y.back()) && std::isfinite(y.front());
}

// The Ceres residual block: the active parameters, each divided by a scale so that the Jacobian
// columns start with unit norm (conditioning of the solve and of the covariance).
class SweepCost final : public ceres::CostFunction {
 public:
  SweepCost(Drive u, std::span<const double> y, double h, FrfModel model, Params fixed,
            std::vector<int> active, std::vector<double> scale)
      : u_(u),
        y_(y),
        h_(h),
        model_(model),
        fixed_(fixed),
        active_(std::move(active)),
        scale_(std::move(scale)) {
    set_num_residuals(static_cast<int>(y.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(active_.size()));
  }

  [[nodiscard]] Params full(const double* x) const {
    Params p = fixed_;
    for (std::size_t i = 0; i < active_.size(); ++i) {
      p[static_cast<std::size_t>(active_[i])] = x[i] * scale_[i];
    }
    return p;
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Params p = full(parameters[0]);
    if (!(p[kW] > 0.0) || !(p[kZeta] >= 0.0)) return false;
    const bool want_jac = jacobians != nullptr && jacobians[0] != nullptr;
    if (want_jac) jac_full_.resize(y_.size() * kAll);
    if (!simulate(u_, h_, model_, p, model_y_, want_jac ? jac_full_.data() : nullptr)) {
      return false;
    }
    const std::size_t na = active_.size();
    for (std::size_t k = 0; k < y_.size(); ++k) {
      residuals[k] = model_y_[k] - y_[k];
      if (!std::isfinite(residuals[k])) return false;
      if (want_jac) {
        for (std::size_t i = 0; i < na; ++i) {
          jacobians[0][k * na + i] =
              jac_full_[k * kAll + static_cast<std::size_t>(active_[i])] * scale_[i];
        }
      }
    }
    return true;
  }

 private:
  Drive u_;
  std::span<const double> y_;
  double h_;
  FrfModel model_;
  Params fixed_;
  std::vector<int> active_;
  std::vector<double> scale_;
  mutable std::vector<double> model_y_,
      jac_full_;  // Ceres evaluates one block serially
};

}  // namespace

Expected<std::vector<double>> sweep_model_response(std::span<const double> input,
                                                   double sample_rate_hz, const SweepModel& model) {
  if (!has_time_domain_model(model.model)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the " + std::string(to_string(model.model)) +
                          " shape is improper (numerator of higher degree than D): no "
                          "time-domain model");
  }
  if (!(sample_rate_hz > 0.0) || !(model.natural_frequency_hz > 0.0) ||
      !(model.damping_ratio >= 0.0) || !std::isfinite(sample_rate_hz)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "sweep_model_response needs fs > 0, f_n > 0 and zeta >= 0");
  }
  std::vector<double> y;
  if (input.empty()) return y;
  const Params p{kTwoPi * model.natural_frequency_hz,
                 model.damping_ratio,
                 model.gain,
                 model.offset,
                 model.initial_state[0],
                 model.initial_state[1]};
  const std::vector<double> us = state_input(input, model.input);
  if (!simulate({us, input}, 1.0 / sample_rate_hz, model.model, p, y, nullptr)) {
    return make_error(ErrorCode::kInvalidArgument, "the model response is not finite");
  }
  return y;
}

namespace {

// The checks of fit_sweep's inputs and start.
Expected<std::size_t> checked_fit_length(std::span<const double> input,
                                         std::span<const double> output, double sample_rate_hz,
                                         const SweepFitOptions& options) {
  const auto length = common_length(input, output);
  if (!length) return std::unexpected(length.error());
  if (!has_time_domain_model(options.model)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the " + std::string(to_string(options.model)) +
                          " shape is improper (numerator of higher degree than D): no "
                          "time-domain model");
  }
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) {
    return make_error(ErrorCode::kInvalidArgument, "the sample rate must be positive and finite");
  }
  const double nyquist_hz = 0.5 * sample_rate_hz;
  if (!(options.initial_natural_frequency_hz > 0.0) ||
      !(options.initial_natural_frequency_hz < nyquist_hz) ||
      !(options.initial_damping_ratio > 0.0) || !std::isfinite(options.initial_damping_ratio)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the time-domain fit needs a start with 0 < f_n < fs/2 and zeta > 0");
  }
  if (!all_finite(input) || !all_finite(output)) {
    return make_error(ErrorCode::kInvalidArgument, "the input or output holds a non-finite value");
  }
  return *length;
}

// The fitted parameters: w_n, zeta and the gain always, the offset and the initial state if asked.
std::vector<int> active_parameters(const SweepFitOptions& options) {
  std::vector<int> active{kW, kZeta, kGain};
  if (options.fit_offset) active.push_back(kOffset);
  if (options.fit_initial_state) {
    active.push_back(kQ0);
    active.push_back(kV0);
  }
  return active;
}

// Start: w_n, zeta given; gain, offset and g * initial state by linear least squares (the model
// is linear in them at fixed w_n, zeta).
Expected<Params> linear_start(const Drive& drive, double h, std::span<const double> output,
                              std::size_t np, const SweepFitOptions& options) {
  const std::size_t n = output.size();
  Params p{kTwoPi * options.initial_natural_frequency_hz,
           options.initial_damping_ratio,
           1.0,
           0.0,
           0.0,
           0.0};
  std::vector<double> forced;
  if (!simulate(drive, h, options.model, p, forced, nullptr)) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the model response at the start is not finite");
  }
  const auto om = output_map(options.model, p[kW], p[kZeta]);
  const Discrete dsc = discretise(p[kW], p[kZeta], h, false);
  Eigen::MatrixXd a(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(np - 2));
  Eigen::Matrix2d pk = Eigen::Matrix2d::Identity();
  for (std::size_t k = 0; k < n; ++k) {
    const auto r = static_cast<Eigen::Index>(k);
    Eigen::Index c = 0;
    a(r, c++) = forced[k];
    if (options.fit_offset) a(r, c++) = 1.0;
    if (options.fit_initial_state) {
      a(r, c++) = om->c0 * pk(0, 0) + om->c1 * pk(1, 0);
      a(r, c++) = om->c0 * pk(0, 1) + om->c1 * pk(1, 1);
      pk = dsc.phi * pk;
    }
  }
  const Eigen::Map<const Eigen::VectorXd> yv(output.data(), static_cast<Eigen::Index>(n));
  const Eigen::VectorXd beta = a.colPivHouseholderQr().solve(yv);
  Eigen::Index c = 0;
  p[kGain] = beta(c++);
  if (!std::isfinite(p[kGain]) || p[kGain] == 0.0) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the output does not follow the input at the starting f_n and zeta");
  }
  if (options.fit_offset) p[kOffset] = beta(c++);
  if (options.fit_initial_state) {
    p[kQ0] = beta(c++) / p[kGain];
    p[kV0] = beta(c++) / p[kGain];
  }
  return p;
}

// Scales: the Jacobian column norms at the start.
Expected<std::vector<double>> jacobian_scales(const Drive& drive, double h, std::size_t n,
                                              const Params& p, const std::vector<int>& active,
                                              FrfModel model) {
  const std::size_t np = active.size();
  std::vector<double> scale(np, 1.0);
  std::vector<double> ys, jac(n * kAll);
  if (!simulate(drive, h, model, p, ys, jac.data())) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the model response at the start is not finite");
  }
  for (std::size_t i = 0; i < np; ++i) {
    double ss = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const double v = jac[k * kAll + static_cast<std::size_t>(active[i])];
      ss += v * v;
    }
    const double norm = std::sqrt(ss);
    if (norm > 0.0 && std::isfinite(norm)) scale[i] = 1.0 / norm;
  }
  return scale;
}

// Standard errors: s^2 (J^T J)^-1 with s^2 = RSS / (N - p) (ceres::Covariance gives (J^T J)^-1 of
// the scaled parameters).
void sweep_standard_errors(ceres::Problem& problem, const ceres::Solver::Summary& summary,
                           std::vector<double>& x, const std::vector<double>& scale, double s2,
                           bool fit_offset, SweepFitResult& r) {
  const std::size_t np = x.size();
  ceres::Covariance covariance(detail::covariance_options(0));  // refuses a singular J^T J
  std::vector<std::pair<const double*, const double*>> blocks{{x.data(), x.data()}};
  if (!detail::compute_covariance(covariance, blocks, problem, summary)) return;
  std::vector<double> c(np * np);
  if (!covariance.GetCovarianceBlock(x.data(), x.data(), c.data())) return;
  auto var = [&](std::size_t i, std::size_t j) { return s2 * c[i * np + j] * scale[i] * scale[j]; };
  r.covariance_ok = var(0, 0) >= 0.0 && var(1, 1) >= 0.0;
  if (!r.covariance_ok) return;
  r.natural_frequency_hz_std = std::sqrt(var(0, 0)) / kTwoPi;
  r.damping_ratio_std = std::sqrt(var(1, 1));
  r.gain_std = std::sqrt(std::max(0.0, var(2, 2)));
  r.correlation_fn_zeta = var(0, 1) / std::sqrt(var(0, 0) * var(1, 1));
  if (fit_offset) r.offset_std = std::sqrt(std::max(0.0, var(3, 3)));
}

}  // namespace

Expected<SweepFitResult> fit_sweep(std::span<const double> input, std::span<const double> output,
                                   double sample_rate_hz, const SweepFitOptions& options) {
  const Expected<std::size_t> length = checked_fit_length(input, output, sample_rate_hz, options);
  if (!length) return std::unexpected(length.error());
  const std::size_t n = *length;
  const std::vector<int> active = active_parameters(options);
  const std::size_t np = active.size();
  if (n < 4 * np) {
    return make_error(ErrorCode::kInvalidArgument,
                      "too few samples for the time-domain fit (" + std::to_string(n) + ")");
  }
  const double h = 1.0 / sample_rate_hz;
  const std::vector<double> u_state = state_input(input, options.input);
  const Drive drive{u_state, input};
  const Expected<Params> start = linear_start(drive, h, output, np, options);
  if (!start) return std::unexpected(start.error());
  const Params& p = *start;
  const Expected<std::vector<double>> scales = jacobian_scales(drive, h, n, p, active, options.model);
  if (!scales) return std::unexpected(scales.error());
  const std::vector<double>& scale = *scales;
  std::vector<double> x(np);
  for (std::size_t i = 0; i < np; ++i) x[i] = p[static_cast<std::size_t>(active[i])] / scale[i];

  auto* cost = new SweepCost(drive, output, h, options.model, p, active, scale);
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  problem.AddResidualBlock(cost, nullptr, x.data());
  // Index 0 is w_n and 1 is zeta (they are always active): 0 < f_n < fs/2, zeta >= 0.
  problem.SetParameterLowerBound(x.data(), 0, 1e-6 * p[kW] / scale[0]);
  problem.SetParameterUpperBound(x.data(), 0, std::numbers::pi * sample_rate_hz / scale[0]);
  problem.SetParameterLowerBound(x.data(), 1, 0.0);

  detail::SolverSettings settings;
  settings.max_iterations = std::max(1, options.max_iterations);
  // Looser than the FRF fit's: each evaluation simulates the whole record, and the scaled
  // parameters' optimum is settled to far below its standard error at 1e-12.
  settings.function_tolerance = 1e-14;
  settings.parameter_tolerance = 1e-12;
  settings.gradient_tolerance = 1e-16;
  const ceres::Solver::Summary summary = detail::solve(problem, settings);

  SweepFitResult r;
  const Params best = cost->full(x.data());
  r.fitted.model = options.model;
  r.fitted.natural_frequency_hz = best[kW] / kTwoPi;
  r.fitted.damping_ratio = best[kZeta];
  r.fitted.gain = best[kGain];
  r.fitted.offset = best[kOffset];
  r.fitted.initial_state = {best[kQ0], best[kV0]};
  r.quality.converged = summary.termination_type == ceres::CONVERGENCE;
  r.quality.termination = summary.message;
  r.quality.iterations = detail::iterations(summary);
  r.quality.residuals = n;
  r.quality.parameters = np;

  std::vector<double> ym;
  if (!simulate(drive, h, options.model, best, ym, nullptr)) {
    return make_error(ErrorCode::kNotIdentifiable, "the fitted model response is not finite");
  }
  const double mean_y = std::accumulate(output.begin(), output.end(), 0.0) / static_cast<double>(n);
  double ss_res = 0.0, ss_tot = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    ss_res += (ym[k] - output[k]) * (ym[k] - output[k]);
    ss_tot += (output[k] - mean_y) * (output[k] - mean_y);
  }
  const double dof = static_cast<double>(n - np);
  const detail::QualityNumbers q = detail::quality_numbers(ss_res, ss_tot, dof, kNaN);
  r.quality.r_squared = q.r_squared;
  r.quality.nrmse = q.nrmse;
  r.quality.residual_rms = q.residual_rms;

  sweep_standard_errors(problem, summary, x, scale, ss_res / dof, options.fit_offset, r);
  if (options.keep_fitted) r.model_output = std::move(ym);
  return r;
}

}  // namespace sdofid
