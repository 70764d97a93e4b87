#include "sdofid/model/crlb.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <cstddef>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace sdofid {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSingularCondition = 1e12;   // crlb.py warns above this
constexpr std::size_t kMaxRows = 10'000'000;  // samples or lines: the Jacobian is held in memory

using Complex = std::complex<double>;

CrlbResult invalid(std::string note) {
  CrlbResult r;
  r.note = std::move(note);
  return r;
}

// Covariance J^-1 of the whitened Jacobian gw (rows divided by the noise std), THEORY.md section 7:
// every column is scaled to unit norm, then J^-1 = D^-1 V S^-2 V^T D^-1 from the SVD of the scaled
// matrix (QR first, so the SVD is of a p x p triangle). Parameters 0 and 1 are f_n and zeta.
CrlbResult bound_from_jacobian(const Eigen::MatrixXd& gw, double fn, double zeta) {
  const Eigen::Index p = gw.cols();
  CrlbResult r;
  r.parameters = static_cast<std::size_t>(p);
  if (gw.rows() < p) {
    r.note = "fewer data than unknowns: the Fisher information is singular";
    r.condition = kInf;
    return r;
  }
  const Eigen::VectorXd norms = gw.colwise().norm().transpose();
  for (Eigen::Index j = 0; j < p; ++j) {
    if (!(norms[j] > 0.0) || !std::isfinite(norms[j])) {
      r.note =
          "a parameter has no influence on the model (zero Jacobian column): the Fisher "
          "information is singular";
      r.condition = kInf;
      return r;
    }
  }
  const Eigen::MatrixXd gs = gw * norms.cwiseInverse().asDiagonal();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(gs);
  const Eigen::MatrixXd rr = qr.matrixQR().topRows(p).triangularView<Eigen::Upper>();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(rr, Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  const double smin = s[p - 1];
  r.condition = smin > 0.0 ? s[0] / smin : kInf;
  if (!(smin > 0.0)) {
    r.note = "the Fisher information is singular: f_n and zeta are not jointly identifiable";
    return r;
  }
  const Eigen::MatrixXd vs = svd.matrixV() * s.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd cov_s = vs * vs.transpose();
  const double var_fn = cov_s(0, 0) / (norms[0] * norms[0]);
  const double var_z = cov_s(1, 1) / (norms[1] * norms[1]);
  const double cov_fz = cov_s(0, 1) / (norms[0] * norms[1]);
  r.std_fn_hz = std::sqrt(var_fn);
  r.std_zeta = std::sqrt(var_z);
  r.rel_fn = r.std_fn_hz / fn;
  r.rel_zeta = zeta != 0.0 ? r.std_zeta / zeta : kInf;
  r.corr_fn_zeta =
      (r.std_fn_hz > 0.0 && r.std_zeta > 0.0) ? cov_fz / (r.std_fn_hz * r.std_zeta) : kNan;
  if (!std::isfinite(r.condition) || r.condition > kSingularCondition) {
    r.note = "the Fisher information is numerically singular (condition " +
             std::to_string(r.condition) +
             "): f_n and zeta are not jointly identifiable, the bound is meaningless";
    return r;
  }
  r.valid = std::isfinite(r.std_fn_hz) && std::isfinite(r.std_zeta);
  if (!r.valid) r.note = "the bound is not finite";
  return r;
}

bool finite_all(std::initializer_list<double> xs) {
  for (double x : xs) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

// Numerator N(Omega, zeta) of H = N / D for each shape (THEORY.md section 4), with dN/dOmega and
// dN/dzeta; and the exponent p of w_n in the physical gain (see FrfGain::kKnown).
struct Numerator {
  Complex n, n_om, n_z;
};
Numerator numerator(FrfModel model, double om, double zeta) {
  const Complex i(0.0, 1.0);
  switch (model) {
    case FrfModel::kReceptance:
    case FrfModel::kAccelerometer:
      return {1.0, 0.0, 0.0};
    case FrfModel::kMobility:
      return {i * om, i, 0.0};
    case FrfModel::kAccelerance:
      return {-om * om, -2.0 * om, 0.0};
    case FrfModel::kBaseRelative:
    case FrfModel::kEccentricMass:
    case FrfModel::kSeismometer:
      return {om * om, 2.0 * om, 0.0};
    case FrfModel::kTransmissibility:
      return {1.0 + 2.0 * i * zeta * om, 2.0 * i * zeta, 2.0 * i * om};
    case FrfModel::kTransmittedForce: {
      const Complex tr = 1.0 + 2.0 * i * zeta * om;
      return {om * om * tr, 2.0 * om * tr + om * om * 2.0 * i * zeta, om * om * 2.0 * i * om};
    }
  }
  return {1.0, 0.0, 0.0};
}

int gain_exponent(FrfModel model) {
  switch (model) {
    case FrfModel::kMobility:
      return 1;
    case FrfModel::kAccelerance:
    case FrfModel::kTransmittedForce:
      return 2;
    case FrfModel::kAccelerometer:
      return -2;
    default:
      return 0;
  }
}

}  // namespace

CrlbResult crlb_free_decay(const DecayCrlbInput& in) {
  const double fn = in.natural_frequency_hz, zeta = in.damping_ratio;
  if (!finite_all({fn, zeta, in.amplitude, in.phase_rad, in.sample_rate_hz, in.noise_std,
                   in.start_time_s})) {
    return invalid("every input must be finite");
  }
  if (fn <= 0.0 || in.sample_rate_hz <= 0.0 || in.samples < 3 || in.noise_std <= 0.0 ||
      zeta < 0.0) {
    return invalid("need f_n > 0, sample rate > 0, samples >= 3, noise std > 0, zeta >= 0");
  }
  if (in.samples > kMaxRows) return invalid("too many samples (more than 10 million)");
  const double wn = kTwoPi * fn;
  // Linear amplitudes of x = a EC + b ES (crlb.py _decay_lin_amplitudes).
  const double a = in.amplitude * std::cos(in.phase_rad);
  double b;
  if (zeta < 1.0) {
    b = -in.amplitude * wn * std::sqrt(1.0 - zeta * zeta) * std::sin(in.phase_rad);
  } else {
    b = -in.amplitude * wn * std::sin(in.phase_rad) + zeta * wn * a;
  }
  const Eigen::Index n = static_cast<Eigen::Index>(in.samples);
  const Eigen::Index p = 4 + (in.offset_unknown ? 1 : 0) + (in.drift_unknown ? 1 : 0);
  Eigen::MatrixXd g(n, p);
  const double inv_sigma = 1.0 / in.noise_std;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = in.start_time_s + static_cast<double>(k) / in.sample_rate_hz;
    const FreeBasis fb = free_basis(t, wn, zeta);
    g(k, 0) = kTwoPi * (a * fb.dec_dwn + b * fb.des_dwn) * inv_sigma;  // d/df_n = 2pi d/dw_n
    g(k, 1) = (a * fb.dec_dzeta + b * fb.des_dzeta) * inv_sigma;
    g(k, 2) = fb.ec * inv_sigma;
    g(k, 3) = fb.es * inv_sigma;
    Eigen::Index c = 4;
    if (in.offset_unknown) g(k, c++) = inv_sigma;
    if (in.drift_unknown) g(k, c++) = t * inv_sigma;
  }
  return bound_from_jacobian(g, fn, zeta);
}

CrlbResult crlb_frf(const FrfCrlbInput& in) {
  const double fn = in.natural_frequency_hz, zeta = in.damping_ratio;
  const std::size_t m = in.frequencies_hz.size();
  if (!finite_all({fn, zeta, in.gain.real(), in.gain.imag()})) {
    return invalid("every input must be finite");
  }
  if (fn <= 0.0 || zeta < 0.0) return invalid("need f_n > 0 and zeta >= 0");
  if (in.gain == 0.0) return invalid("the gain must be non-zero");
  if (m == 0) return invalid("no frequency lines");
  if (m > kMaxRows) return invalid("too many frequency lines (more than 10 million)");
  if (!in.noise_std_per_line.empty() && in.noise_std_per_line.size() != m) {
    return invalid("noise_std_per_line must have one value per frequency line");
  }
  for (std::size_t j = 0; j < m; ++j) {
    const double s = in.noise_std_per_line.empty() ? in.noise_std : in.noise_std_per_line[j];
    if (!(s > 0.0) || !std::isfinite(s)) return invalid("every noise std must be > 0 and finite");
    if (!std::isfinite(in.frequencies_hz[j])) return invalid("every frequency must be finite");
  }
  FrfGain treatment = in.gain_treatment;
  if (treatment == FrfGain::kDefault) {
    treatment = (in.model == FrfModel::kBaseRelative || in.model == FrfModel::kTransmissibility)
                    ? FrfGain::kKnown
                    : FrfGain::kUnknownReal;
  }
  const Eigen::Index nuis = treatment == FrfGain::kKnown         ? 0
                            : treatment == FrfGain::kUnknownReal ? 1
                                                                 : 2;
  const Eigen::Index rows = static_cast<Eigen::Index>(m);
  Eigen::MatrixXd g(2 * rows, 2 + nuis);
  const double p = treatment == FrfGain::kKnown ? gain_exponent(in.model) : 0.0;
  const double component = in.noise_is == FrfNoise::kTotal ? 1.0 / std::sqrt(2.0) : 1.0;
  const Complex i(0.0, 1.0);
  for (std::size_t j = 0; j < m; ++j) {
    const double om = in.frequencies_hz[j] / fn;
    const Complex d(1.0 - om * om, 2.0 * zeta * om);
    const Complex d_om(-2.0 * om, 2.0 * zeta), d_z(0.0, 2.0 * om);
    const Numerator nm = numerator(in.model, om, zeta);
    const Complex shape = nm.n / d;
    const Complex shape_om = nm.n_om / d - nm.n * d_om / (d * d);
    const Complex shape_z = nm.n_z / d - nm.n * d_z / (d * d);
    // dOmega/df_n = -Omega / f_n; a known physical constant adds d/df_n (f_n/f_n0)^p = p / f_n.
    const Complex h_fn = in.gain * (shape_om * (-om / fn) + (p / fn) * shape);
    const Complex h_z = in.gain * shape_z;
    const double s =
        (in.noise_std_per_line.empty() ? in.noise_std : in.noise_std_per_line[j]) * component;
    Complex cols[4] = {h_fn, h_z, 0.0, 0.0};
    if (treatment == FrfGain::kUnknownReal) {
      cols[2] = in.gain * shape;  // d/dc of c g shape at c = 1
    } else if (treatment == FrfGain::kUnknownComplex) {
      cols[2] = shape;      // d/d Re(g)
      cols[3] = i * shape;  // d/d Im(g)
    }
    const Eigen::Index r = static_cast<Eigen::Index>(j);
    for (Eigen::Index c = 0; c < 2 + nuis; ++c) {
      g(r, c) = cols[c].real() / s;
      g(rows + r, c) = cols[c].imag() / s;
    }
  }
  return bound_from_jacobian(g, fn, zeta);
}

CrlbResult decay_crlb_asymptotic(double fn, double zeta, double amplitude, double fs,
                                 std::size_t samples, double sigma) {
  if (!finite_all({fn, zeta, amplitude, fs, sigma}) || fn <= 0.0 || zeta < 0.0 || zeta >= 1.0 ||
      fs <= 0.0 || samples < 3 || sigma <= 0.0 || amplitude == 0.0) {
    return invalid("need f_n > 0, 0 <= zeta < 1, fs > 0, samples >= 3, sigma > 0, A != 0");
  }
  const double wn = kTwoPi * fn, alpha = zeta * wn;
  const double t_end = static_cast<double>(samples) / fs;
  double i0, i1, i2;
  if (alpha * t_end < 1e-3) {  // essentially undamped: I_k = T^(k+1) / (k+1)
    i0 = t_end;
    i1 = t_end * t_end / 2.0;
    i2 = t_end * t_end * t_end / 3.0;
  } else {
    const double b = 2.0 * alpha, bt = b * t_end, e = std::exp(-bt);
    i0 = (1.0 - e) / b;
    i1 = (1.0 - e * (1.0 + bt)) / (b * b);
    i2 = (2.0 - e * (2.0 + 2.0 * bt + bt * bt)) / (b * b * b);
  }
  const double v = 2.0 * sigma * sigma / (fs * amplitude * amplitude * (i2 - i1 * i1 / i0));
  CrlbResult r;
  r.std_fn_hz = std::sqrt(v) / kTwoPi;
  r.std_zeta = std::sqrt(v) * std::sqrt(1.0 - zeta * zeta) / wn;
  r.rel_fn = r.std_fn_hz / fn;
  r.rel_zeta = zeta != 0.0 ? r.std_zeta / zeta : kInf;
  r.valid = std::isfinite(r.std_fn_hz) && std::isfinite(r.std_zeta);
  return r;
}

CrlbResult frf_crlb_asymptotic(double fn, double zeta, double df, double snr_peak) {
  if (!finite_all({fn, zeta, df, snr_peak}) || fn <= 0.0 || zeta <= 0.0 || df <= 0.0 ||
      snr_peak <= 0.0) {
    return invalid("need f_n > 0, zeta > 0, line spacing > 0, peak SNR > 0");
  }
  const double n_hp = 2.0 * zeta * fn / df;
  const double pi = kTwoPi / 2.0;
  CrlbResult r;
  r.std_zeta = zeta * std::sqrt(8.0 / pi) / (std::sqrt(n_hp) * snr_peak);
  r.std_fn_hz = zeta * fn * std::sqrt(4.0 / pi) / (std::sqrt(n_hp) * snr_peak);
  r.rel_fn = r.std_fn_hz / fn;
  r.rel_zeta = r.std_zeta / zeta;
  r.valid = true;
  return r;
}

}  // namespace sdofid
