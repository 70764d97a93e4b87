#include "sdofid/model/simulate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace sdofid {
namespace {

// Larger requests are refused (an empty record) rather than risking an allocation failure.
constexpr std::size_t kMaxSamples = 500'000'000;

bool finite_all(std::initializer_list<double> xs) {
  for (double x : xs) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

// Standard normal deviates from std::mt19937_64 (fully specified by the standard) by the Box-Muller
// transform, so that a seed gives the same numbers with every standard library.
class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed) : engine_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = uniform(), u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(kTwoPi * u2);
    has_spare_ = true;
    return r * std::cos(kTwoPi * u2);
  }

 private:
  // Uniform in (0, 1): 53 random bits, centred in their cell (never 0, never 1).
  double uniform() { return (static_cast<double>(engine_() >> 11) + 0.5) * 0x1.0p-53; }
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

struct InitialState {
  double d0 = 0.0, v0 = 0.0;
};

// crlb.py's amplitude/phase convention (THEORY.md section 2) -> initial conditions: zeta < 1: A
// exp(-alpha t) cos(w_d t + phi); zeta >= 1: x(0) = A cos phi, x'(0) = -A w_n sin phi.
InitialState initial_state(double fn, double zeta, double amplitude, double phase) {
  const double wn = kTwoPi * fn;
  InitialState s;
  s.d0 = amplitude * std::cos(phase);
  if (zeta < 1.0) {
    const double wd = wn * std::sqrt(1.0 - zeta * zeta);
    s.v0 = -amplitude * (zeta * wn * std::cos(phase) + wd * std::sin(phase));
  } else {
    s.v0 = -amplitude * wn * std::sin(phase);
  }
  return s;
}

// The inverse: amplitude and phase of the free response from x(0) = d0, x'(0) = v0 (eq. 60: x =
// exp(-alpha t) [d0 cos(w_d t) + (v0 + alpha d0) / w_d sin(w_d t)]).
void amplitude_phase(double fn, double zeta, InitialState s, double* amplitude, double* phase) {
  const double wn = kTwoPi * fn;
  const double quad =
      zeta < 1.0 ? (s.v0 + zeta * wn * s.d0) / (wn * std::sqrt(1.0 - zeta * zeta)) : s.v0 / wn;
  *amplitude = std::hypot(s.d0, quad);
  *phase = std::atan2(-quad, s.d0);
}

int derivative_order(Quantity q) {
  switch (q) {
    case Quantity::kDisplacement:
      return 0;
    case Quantity::kVelocity:
      return 1;
    case Quantity::kAcceleration:
      return 2;
  }
  return 0;
}

// Initial state of the recorded quantity (see DecaySimulation): the m-th derivative of the unit
// displacement, via x'' = -2 zeta w_n x' - w_n^2 x (eq. 38 with f = 0), rescaled to amplitude A.
InitialState record_state(const DecaySimulation& s) {
  const double wn = kTwoPi * s.natural_frequency_hz, zeta = s.damping_ratio;
  InitialState y = initial_state(s.natural_frequency_hz, zeta, 1.0, s.phase_rad);
  for (int k = 0; k < derivative_order(s.quantity); ++k) {
    y = {y.v0, -2.0 * zeta * wn * y.v0 - wn * wn * y.d0};
  }
  double a = 0.0, phi = 0.0;
  amplitude_phase(s.natural_frequency_hz, zeta, y, &a, &phi);
  const double scale = a > 0.0 ? s.amplitude / a : 0.0;
  return {y.d0 * scale, y.v0 * scale};
}

bool valid_decay(const DecaySimulation& s) {
  if (!finite_all({s.natural_frequency_hz, s.damping_ratio, s.sample_rate_hz, s.amplitude,
                   s.phase_rad, s.offset, s.drift_per_s, s.noise_std, s.quantization_step})) {
    return false;
  }
  if (s.natural_frequency_hz <= 0.0 || s.damping_ratio < 0.0 || s.sample_rate_hz <= 0.0 ||
      s.samples == 0 || s.noise_std < 0.0 || s.quantization_step < 0.0) {
    return false;
  }
  if (s.samples > kMaxSamples || s.pretrigger_samples > kMaxSamples) return false;
  if (s.second_mode) {
    const SecondMode& m = *s.second_mode;
    if (!finite_all({m.natural_frequency_hz, m.damping_ratio, m.relative_amplitude, m.phase_rad}) ||
        m.natural_frequency_hz <= 0.0 || m.damping_ratio < 0.0) {
      return false;
    }
  }
  if (s.excitation) {
    const ImpactChannel& e = *s.excitation;
    if (!finite_all({e.peak, e.offset, e.noise_std}) || e.noise_std < 0.0) return false;
  }
  return true;
}

std::string default_decay_name(Quantity q) {
  switch (q) {
    case Quantity::kDisplacement:
      return "disp_m";
    case Quantity::kVelocity:
      return "vel_ms";
    case Quantity::kAcceleration:
      return "accel_ms2";
  }
  return "response";
}

}  // namespace

TimeRecord simulate_free_decay(const DecaySimulation& s) {
  TimeRecord rec;
  if (!valid_decay(s)) return rec;
  const std::size_t total = s.pretrigger_samples + s.samples;
  const double fs = s.sample_rate_hz;
  rec.sample_rate_hz = fs;
  rec.time_s.resize(total);
  for (std::size_t k = 0; k < total; ++k) rec.time_s[k] = static_cast<double>(k) / fs;

  const InitialState y0 = record_state(s);
  InitialState m0;
  if (s.second_mode) {
    const SecondMode& m = *s.second_mode;
    m0 = initial_state(m.natural_frequency_hz, m.damping_ratio, m.relative_amplitude * s.amplitude,
                       m.phase_rad);
  }
  Channel response;
  response.name = s.channel_name.empty() ? default_decay_name(s.quantity) : s.channel_name;
  response.values.resize(total);
  NormalSource noise(s.seed);
  for (std::size_t k = 0; k < total; ++k) {
    double v = 0.0;
    if (k >= s.pretrigger_samples) {
      const double tr = static_cast<double>(k - s.pretrigger_samples) / fs;  // since release
      v = free_response(tr, s.natural_frequency_hz, s.damping_ratio, y0.d0, y0.v0);
      if (s.second_mode) {
        v += free_response(tr, s.second_mode->natural_frequency_hz, s.second_mode->damping_ratio,
                           m0.d0, m0.v0);
      }
    }
    v += s.offset + s.drift_per_s * rec.time_s[k];
    if (s.noise_std > 0.0) v += s.noise_std * noise();
    if (s.quantization_step > 0.0) v = s.quantization_step * std::round(v / s.quantization_step);
    response.values[k] = v;
  }
  if (s.excitation) {
    const ImpactChannel& e = *s.excitation;
    Channel ex;
    ex.name = e.name;
    ex.values.assign(total, e.offset);
    for (std::size_t i = 0; i < e.pulse_samples && s.pretrigger_samples + i < total; ++i) {
      ex.values[s.pretrigger_samples + i] +=
          e.peak * std::sin(kTwoPi / 2.0 * (static_cast<double>(i) + 0.5) /
                            static_cast<double>(e.pulse_samples));
    }
    if (e.noise_std > 0.0) {
      for (double& v : ex.values) v += e.noise_std * noise();
    }
    rec.channels.push_back(std::move(ex));
  }
  rec.channels.push_back(std::move(response));
  return rec;
}

DecayCrlbInput decay_crlb_input(const DecaySimulation& s) {
  DecayCrlbInput in;
  in.natural_frequency_hz = s.natural_frequency_hz;
  in.damping_ratio = s.damping_ratio;
  in.sample_rate_hz = s.sample_rate_hz;
  in.samples = s.samples;
  in.noise_std =
      std::sqrt(s.noise_std * s.noise_std + s.quantization_step * s.quantization_step / 12.0);
  in.offset_unknown = true;
  in.drift_unknown = s.drift_per_s != 0.0;
  if (valid_decay(s)) {
    double a = 0.0, phi = 0.0;
    amplitude_phase(s.natural_frequency_hz, s.damping_ratio, record_state(s), &a, &phi);
    in.amplitude = a;
    in.phase_rad = phi;
  } else {
    in.amplitude = std::nan("");
  }
  return in;
}

namespace {

bool valid_frf(const FrfSimulation& s) {
  if (!finite_all(
          {s.natural_frequency_hz, s.damping_ratio, s.gain.real(), s.gain.imag(), s.noise_std}) ||
      s.natural_frequency_hz <= 0.0 || s.damping_ratio < 0.0 || s.noise_std < 0.0) {
    return false;
  }
  if (!s.frequencies_hz.empty()) {
    for (std::size_t j = 0; j < s.frequencies_hz.size(); ++j) {
      if (!std::isfinite(s.frequencies_hz[j])) return false;
      if (j > 0 && !(s.frequencies_hz[j] > s.frequencies_hz[j - 1])) return false;
    }
    return true;
  }
  if (!finite_all({s.min_frequency_hz, s.max_frequency_hz}) || s.lines == 0 ||
      s.lines > kMaxSamples || s.min_frequency_hz > s.max_frequency_hz ||
      s.min_frequency_hz < 0.0) {
    return false;
  }
  if (s.lines == 1 && s.min_frequency_hz != s.max_frequency_hz) return false;
  if (s.lines > 1 && !(s.max_frequency_hz > s.min_frequency_hz)) return false;
  if (s.spacing == LineSpacing::kLogarithmic && !(s.min_frequency_hz > 0.0)) return false;
  return true;
}

std::vector<double> frf_lines(const FrfSimulation& s) {
  if (!s.frequencies_hz.empty()) return s.frequencies_hz;
  std::vector<double> f(s.lines, s.min_frequency_hz);
  if (s.lines < 2) return f;
  const double last = static_cast<double>(s.lines - 1);
  const double log_ratio = s.spacing == LineSpacing::kLogarithmic
                               ? std::log(s.max_frequency_hz / s.min_frequency_hz)
                               : 0.0;
  for (std::size_t j = 0; j < s.lines; ++j) {
    const double u = static_cast<double>(j) / last;
    f[j] = s.spacing == LineSpacing::kUniform
               ? s.min_frequency_hz + (s.max_frequency_hz - s.min_frequency_hz) * u
               : s.min_frequency_hz * std::exp(log_ratio * u);
  }
  f.back() = s.max_frequency_hz;
  return f;
}

}  // namespace

FrfRecord simulate_frf(const FrfSimulation& s) {
  FrfRecord rec;
  if (!valid_frf(s)) return rec;
  rec.name = s.name;
  rec.has_phase = true;
  rec.frequency_hz = frf_lines(s);
  rec.response.resize(rec.frequency_hz.size());
  NormalSource noise(s.seed);
  const double part = s.noise_std / std::sqrt(2.0);  // std of Re E and of Im E
  for (std::size_t j = 0; j < rec.frequency_hz.size(); ++j) {
    const std::complex<double> h =
        s.gain * frf_shape(s.model, rec.frequency_hz[j] / s.natural_frequency_hz, s.damping_ratio);
    std::complex<double> y = h;
    if (s.noise_std > 0.0) {
      const double re = noise();
      const double im = noise();
      y += part * std::complex<double>(re, im);
    }
    rec.response[j] = y;
    if (s.coherence) {
      const double p = std::norm(h);
      rec.coherence.push_back(
          p + s.noise_std * s.noise_std > 0.0 ? p / (p + s.noise_std * s.noise_std) : 1.0);
    }
  }
  return rec;
}

FrfCrlbInput frf_crlb_input(const FrfSimulation& s) {
  FrfCrlbInput in;
  in.natural_frequency_hz = s.natural_frequency_hz;
  in.damping_ratio = s.damping_ratio;
  in.model = s.model;
  in.gain = s.gain;
  in.frequencies_hz = valid_frf(s) ? frf_lines(s) : std::vector<double>{};
  in.noise_std = s.noise_std;
  in.noise_is = FrfNoise::kTotal;
  in.gain_treatment = FrfGain::kUnknownComplex;
  return in;
}

double sweep_phase_rad(const SweepSimulation& s, double t) noexcept {
  const double f0 = s.start_frequency_hz, f1 = s.end_frequency_hz, dur = s.duration_s;
  if (s.law == SweepLaw::kLogarithmic && f0 > 0.0 && f1 > 0.0 && f0 != f1) {
    const double k = std::log(f1 / f0) / dur;
    return kTwoPi * f0 * std::expm1(k * t) / k;
  }
  return kTwoPi * (f0 * t + 0.5 * (f1 - f0) * t * t / dur);
}

double sweep_frequency_hz(const SweepSimulation& s, double t) noexcept {
  const double f0 = s.start_frequency_hz, f1 = s.end_frequency_hz, dur = s.duration_s;
  if (s.law == SweepLaw::kLogarithmic && f0 > 0.0 && f1 > 0.0 && f0 != f1) {
    return f0 * std::exp(std::log(f1 / f0) * t / dur);
  }
  return f0 + (f1 - f0) * t / dur;
}

namespace {

// Output = sum_k c[k] q^(k) / w_n^k with N(Omega) = sum_k c[k] (i Omega)^k (THEORY.md section 4).
std::array<double, 4> output_coefficients(FrfModel model, double zeta) {
  switch (model) {
    case FrfModel::kReceptance:
    case FrfModel::kAccelerometer:
      return {1.0, 0.0, 0.0, 0.0};
    case FrfModel::kMobility:
      return {0.0, 1.0, 0.0, 0.0};
    case FrfModel::kAccelerance:
      return {0.0, 0.0, 1.0, 0.0};
    case FrfModel::kBaseRelative:
    case FrfModel::kEccentricMass:
    case FrfModel::kSeismometer:
      return {0.0, 0.0, -1.0, 0.0};
    case FrfModel::kTransmissibility:
      return {1.0, 2.0 * zeta, 0.0, 0.0};
    case FrfModel::kTransmittedForce:
      return {0.0, 0.0, -1.0, -2.0 * zeta};
  }
  return {1.0, 0.0, 0.0, 0.0};
}

std::pair<std::string, std::string> default_sweep_names(FrfModel model) {
  switch (model) {
    case FrfModel::kReceptance:
      return {"force_n", "disp_m"};
    case FrfModel::kMobility:
      return {"force_n", "vel_ms"};
    case FrfModel::kAccelerance:
      return {"force_n", "accel_ms2"};
    case FrfModel::kBaseRelative:
      return {"base_accel_ms2", "rel_accel_ms2"};
    case FrfModel::kTransmissibility:
      return {"base_accel_ms2", "accel_ms2"};
    case FrfModel::kEccentricMass:
      return {"excitation", "disp_m"};
    case FrfModel::kTransmittedForce:
      return {"excitation", "force_n"};
    case FrfModel::kSeismometer:
      return {"base_vel_ms", "output_v"};
    case FrfModel::kAccelerometer:
      return {"base_accel_ms2", "output_v"};
  }
  return {"input", "output"};
}

}  // namespace

TimeRecord simulate_sweep(const SweepSimulation& s) {
  TimeRecord rec;
  if (!finite_all({s.natural_frequency_hz, s.damping_ratio, s.gain, s.start_frequency_hz,
                   s.end_frequency_hz, s.duration_s, s.sample_rate_hz, s.input_amplitude,
                   s.input_noise_std, s.output_noise_std}) ||
      s.natural_frequency_hz <= 0.0 || s.damping_ratio < 0.0 || s.start_frequency_hz <= 0.0 ||
      s.end_frequency_hz <= 0.0 || s.duration_s <= 0.0 || s.sample_rate_hz <= 0.0 ||
      s.substeps < 1 || s.input_noise_std < 0.0 || s.output_noise_std < 0.0) {
    return rec;
  }
  const double count = std::round(s.duration_s * s.sample_rate_hz);
  if (count < 1.0 || count > static_cast<double>(kMaxSamples)) return rec;
  const auto n = static_cast<std::size_t>(count);
  const double fs = s.sample_rate_hz, wn = kTwoPi * s.natural_frequency_hz;
  const double zeta = s.damping_ratio, wn2 = wn * wn;
  const std::array<double, 4> c = output_coefficients(s.model, zeta);
  const auto u = [&](double t) { return s.input_amplitude * std::sin(sweep_phase_rad(s, t)); };
  const auto du = [&](double t) {
    return s.input_amplitude * std::cos(sweep_phase_rad(s, t)) * kTwoPi * sweep_frequency_hz(s, t);
  };
  // q'' + 2 zeta w_n q' + w_n^2 q = w_n^2 u (Q / U = 1 / D), classical RK4.
  const auto accel = [&](double q, double v, double ut) {
    return wn2 * ut - 2.0 * zeta * wn * v - wn2 * q;
  };
  const auto [in_name, out_name] = default_sweep_names(s.model);
  Channel input, output;
  input.name = s.input_name.empty() ? in_name : s.input_name;
  output.name = s.output_name.empty() ? out_name : s.output_name;
  rec.sample_rate_hz = fs;
  rec.time_s.resize(n);
  input.values.resize(n);
  output.values.resize(n);
  const double h = 1.0 / (fs * s.substeps);
  double q = 0.0, v = 0.0;  // at rest at t = 0
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / fs;
    rec.time_s[k] = t;
    const double ut = u(t);
    const double a = accel(q, v, ut);
    const double jerk = wn2 * du(t) - 2.0 * zeta * wn * a - wn2 * v;
    input.values[k] = ut;
    output.values[k] =
        s.gain * (c[0] * q + c[1] * v / wn + c[2] * a / wn2 + c[3] * jerk / (wn2 * wn));
    if (k + 1 == n) break;
    double u0 = ut;
    for (int i = 0; i < s.substeps; ++i) {
      const double t0 = static_cast<double>(k * static_cast<std::size_t>(s.substeps) + i) * h;
      const double um = u(t0 + 0.5 * h), u1 = u(t0 + h);
      const double k1q = v, k1v = accel(q, v, u0);
      const double k2q = v + 0.5 * h * k1v, k2v = accel(q + 0.5 * h * k1q, k2q, um);
      const double k3q = v + 0.5 * h * k2v, k3v = accel(q + 0.5 * h * k2q, k3q, um);
      const double k4q = v + h * k3v, k4v = accel(q + h * k3q, k4q, u1);
      q += h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
      v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
      u0 = u1;
    }
  }
  NormalSource noise(s.seed);
  if (s.input_noise_std > 0.0) {
    for (double& x : input.values) x += s.input_noise_std * noise();
  }
  if (s.output_noise_std > 0.0) {
    for (double& x : output.values) x += s.output_noise_std * noise();
  }
  rec.channels.push_back(std::move(input));
  rec.channels.push_back(std::move(output));
  return rec;
}

namespace {

bool valid_ambient(const AmbientSimulation& s) {
  if (s.modes.empty() || s.samples < 2 || s.samples > kMaxSamples || !(s.sample_rate_hz > 0.0) || !(s.noise_relative >= 0.0) ||
      s.quantity == Quantity::kAcceleration) {
    return false;
  }
  const std::size_t m = s.modes.front().shape.size();
  return m > 0 && std::all_of(s.modes.begin(), s.modes.end(), [&](const AmbientMode& mode) {
           return mode.shape.size() == m && mode.natural_frequency_hz > 0.0 &&
                  mode.damping_ratio > 0.0 && mode.damping_ratio < 1.0;
         });
}

// One mode's sampled state (displacement, velocity), exactly: x_{k+1} = Phi x_k + L e_k.
std::vector<double> ambient_mode_series(const AmbientMode& mode, const AmbientSimulation& s,
                                        NormalSource& normal) {
  const double w = kTwoPi * mode.natural_frequency_hz, z = mode.damping_ratio;
  const double wd = w * std::sqrt(1.0 - z * z), dt = 1.0 / s.sample_rate_hz;
  const double e = std::exp(-z * w * dt), c = std::cos(wd * dt), sn = std::sin(wd * dt);
  const double p11 = e * (c + z * w / wd * sn), p12 = e * sn / wd;
  const double p21 = -w * w * e * sn / wd, p22 = e * (c - z * w / wd * sn);
  const double v = w * w;  // stationary covariance diag(1, w^2)
  const double q11 = 1.0 - (p11 * p11 + p12 * p12 * v);
  const double q12 = -(p11 * p21 + p12 * p22 * v);
  const double q22 = v - (p21 * p21 + p22 * p22 * v);
  const double l11 = std::sqrt(std::max(q11, 0.0));
  const double l21 = l11 > 0.0 ? q12 / l11 : 0.0;
  const double l22 = std::sqrt(std::max(q22 - l21 * l21, 0.0));
  double x = normal(), y = w * normal();
  std::vector<double> out(s.samples);
  const bool velocity = s.quantity == Quantity::kVelocity;
  for (std::size_t k = 0; k < s.samples; ++k) {
    out[k] = velocity ? y / w : x;
    const double a = normal(), b = normal();
    const double xn = p11 * x + p12 * y + l11 * a;
    const double yn = p21 * x + p22 * y + l21 * a + l22 * b;
    x = xn;
    y = yn;
  }
  return out;
}

}  // namespace

TimeRecord simulate_ambient(const AmbientSimulation& s) {
  TimeRecord rec;
  if (!valid_ambient(s)) return rec;
  const std::size_t m = s.modes.front().shape.size();
  NormalSource normal(s.seed);
  rec.sample_rate_hz = s.sample_rate_hz;
  rec.time_s.resize(s.samples);
  for (std::size_t k = 0; k < s.samples; ++k) rec.time_s[k] = static_cast<double>(k) / s.sample_rate_hz;
  rec.channels.resize(m);
  for (std::size_t c = 0; c < m; ++c) {
    rec.channels[c].name = "ch" + std::to_string(c + 1);
    rec.channels[c].values.assign(s.samples, 0.0);
  }
  for (const AmbientMode& mode : s.modes) {
    const auto q = ambient_mode_series(mode, s, normal);
    for (std::size_t c = 0; c < m; ++c) {
      for (std::size_t k = 0; k < s.samples; ++k) rec.channels[c].values[k] += mode.shape[c] * q[k];
    }
  }
  double rms0 = 0.0;
  for (double v : rec.channels[0].values) rms0 += v * v;
  rms0 = std::sqrt(rms0 / static_cast<double>(s.samples));
  for (auto& ch : rec.channels) {
    double rms = 0.0;
    for (double v : ch.values) rms += v * v;
    rms = std::sqrt(rms / static_cast<double>(s.samples));
    for (const AmbientTone& t : s.tones) {
      const double a = std::sqrt(2.0) * t.relative_amplitude * rms0;
      for (std::size_t k = 0; k < s.samples; ++k) ch.values[k] += a * std::sin(kTwoPi * t.frequency_hz * rec.time_s[k]);
    }
    for (double& v : ch.values) v += s.noise_relative * rms * normal();
  }
  return rec;
}

}  // namespace sdofid
