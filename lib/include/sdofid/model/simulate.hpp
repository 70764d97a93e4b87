// Seeded synthetic records (free decays, FRF tables, swept-sine tests) for tests, benchmarks and
// the sample records. Deterministic: the same parameters and seed give the same record, bit for
// bit, on every run (std::mt19937_64 with a Box-Muller transform written here, not
// std::normal_distribution, whose output the standard leaves to the library).
#pragma once

#include <complex>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sdofid/model/crlb.hpp"
#include "sdofid/model/oscillator.hpp"
#include "sdofid/core/record.hpp"

namespace sdofid {

/// What a free-decay record measures.
enum class Quantity { kDisplacement, kVelocity, kAcceleration };

/// A weaker second mode added to a decay record (in the recorded quantity, from the release):
/// relative_amplitude * A * exp(-zeta2 w2 t) cos(w_d2 t + phase_rad) (crlb.py's conventions, as
/// DecaySimulation's for the record itself, also for zeta2 >= 1).
struct SecondMode {
  double natural_frequency_hz = 0.0;
  double damping_ratio = 0.01;
  double relative_amplitude = 0.1;
  double phase_rad = 0.0;
};

/// An impact-hammer style excitation channel beside the response: a half-sine pulse of
/// pulse_samples samples starting at the release sample, plus offset and white noise. It is
/// illustrative only: the response is the free decay, not the pulse convolved with the system.
struct ImpactChannel {
  std::string name = "excitation";
  double peak = 1.0;
  std::size_t pulse_samples = 3;
  double offset = 0.0;
  double noise_std = 0.0;
};

/// A free decay (THEORY.md section 2) with the defects of a measured one.
///
/// Definition of the record. Let x(t) be the displacement, in crlb.py's convention with unit
/// amplitude and phase phi = phase_rad:
///
///     zeta < 1 : x = exp(-alpha t) cos(w_d t + phi)
///     zeta >= 1: x(0) = cos(phi), x'(0) = -w_n sin(phi)   (phi = 0: released from rest)
///
/// The response y is x, x' or x'' (m = 0, 1, 2 after `quantity`), rescaled so that its own
/// amplitude in the same convention is A = `amplitude`:
///
///     zeta < 1 : y = A exp(-alpha t) cos(w_d t + phi_y),  phi_y = phi + m acos(-zeta)
///     zeta >= 1: y(0) = A cos(phi_y), y'(0) = -A w_n sin(phi_y)
///
/// So A is the initial envelope (zeta < 1) of the recorded channel whatever it measures,
/// SNR_dB = 20 log10(A / noise_std), and decay_crlb_input() gives A, phi_y and the rest for
/// crlb_free_decay of the same record.
///
/// The record has pretrigger_samples + samples samples at t_k = k / sample_rate_hz; the release
/// is at sample pretrigger_samples (response 0 before it). Every sample then gets, in order:
/// + second mode, + offset + drift_per_s * t_k, + N(0, noise_std^2), then rounding to a multiple
/// of quantization_step (when > 0).
struct DecaySimulation {
  double natural_frequency_hz = 10.0;
  double damping_ratio = 0.02;  ///< >= 0, any regime
  double sample_rate_hz = 1000.0;
  std::size_t samples = 2000;  ///< samples from the release on
  double amplitude = 1.0;      ///< A, see above
  double phase_rad = 0.0;      ///< phi of the displacement, see above
  Quantity quantity = Quantity::kDisplacement;
  double offset = 0.0;
  double drift_per_s = 0.0;  ///< linear drift, record units per second
  std::size_t pretrigger_samples = 0;
  std::optional<SecondMode> second_mode;
  double noise_std = 0.0;  ///< white Gaussian noise on the response
  double quantization_step = 0.0;
  std::optional<ImpactChannel> excitation;  ///< when set, channel 0 (the response is channel 1)
  std::uint64_t seed = 1;
  /// Response channel name; empty: "disp_m", "vel_ms" or "accel_ms2" after `quantity`.
  std::string channel_name;
};

/// The simulated decay (channels: [excitation,] response). Noise is drawn for the response first,
/// then for the excitation. Invalid parameters (non-finite, f_n <= 0, zeta < 0, sample rate <= 0,
/// no samples, negative noise or step) give an empty record (size() == 0, no channels).
[[nodiscard]] TimeRecord simulate_free_decay(const DecaySimulation& simulation);

/// The CRLB input of the same record's decay part (from the release on; the pre-trigger part and
/// the second mode are ignored): amplitude A, the record's phase phi_y (see DecaySimulation),
/// offset unknown, drift unknown when drift_per_s != 0, and noise std
/// sqrt(noise_std^2 + quantization_step^2 / 12) (quantisation taken as white noise).
[[nodiscard]] DecayCrlbInput decay_crlb_input(const DecaySimulation& simulation);

/// How FRF lines are placed between min_frequency_hz and max_frequency_hz (both included).
enum class LineSpacing { kUniform, kLogarithmic };

/// An FRF table Y_j = gain * frf_shape(model, f_j / f_n, zeta) + E_j (THEORY.md section 4) with
/// circular complex Gaussian noise of total variance E|E_j|^2 = noise_std^2, i.e. Re E_j and Im E_j
/// independent N(0, noise_std^2 / 2): crlb.py's sigma_is="total" (FrfNoise::kTotal). Noise is drawn
/// line by line, real part first.
struct FrfSimulation {
  double natural_frequency_hz = 10.0;
  double damping_ratio = 0.02;
  FrfModel model = FrfModel::kReceptance;
  std::complex<double> gain = 1.0;
  double min_frequency_hz = 1.0;
  double max_frequency_hz = 20.0;
  std::size_t lines = 200;  ///< >= 2 (1 only with min == max)
  LineSpacing spacing = LineSpacing::kUniform;
  std::vector<double> frequencies_hz;  ///< when non-empty, these lines instead of the above
  double noise_std = 0.0;
  /// Add a coherence column: gamma_j^2 = |H_j|^2 / (|H_j|^2 + noise_std^2), the expected
  /// coherence of an H1 estimate whose output noise gives H the variance noise_std^2 (not random).
  bool coherence = false;
  std::uint64_t seed = 1;
  std::string name = "H";
};

/// The simulated FRF (has_phase = true). Invalid parameters (non-finite, f_n <= 0, zeta < 0, no
/// lines, f_min > f_max, f_min <= 0 with log spacing, negative noise) give an empty record.
[[nodiscard]] FrfRecord simulate_frf(const FrfSimulation& simulation);

/// The CRLB input of the same table: complex gain unknown (what sdofid's FRF fit estimates), noise
/// FrfNoise::kTotal with noise_std.
[[nodiscard]] FrfCrlbInput frf_crlb_input(const FrfSimulation& simulation);

/// Instantaneous frequency law of a swept sine.
enum class SweepLaw {
  kLinear,       ///< f(t) = f0 + (f1 - f0) t / T
  kLogarithmic,  ///< f(t) = f0 (f1 / f0)^(t / T)
};

/// A swept-sine test: input u(t) = input_amplitude sin(theta(t)), theta' = 2 pi f(t),
/// theta(0) = 0, and the output of the oscillator started at rest at t = 0, whose FRF
/// output / input is gain * frf_shape(model, Omega, zeta) (THEORY.md section 4):
///
///     q'' + 2 zeta w_n q' + w_n^2 q = w_n^2 u            (Q / U = 1 / D)
///     y = gain * sum_k c_k q^(k) / w_n^k,   N(Omega) = sum_k c_k (i Omega)^k
///
/// e.g. receptance y = gain q (force -> displacement, gain = 1/k); accelerance
/// y = gain q'' / w_n^2 (force -> acceleration, gain = 1/m); transmissibility
/// y = gain (q + 2 zeta q' / w_n) (base acceleration -> absolute acceleration); base-relative
/// y = -gain q'' / w_n^2 (base acceleration -> relative acceleration). q is integrated by
/// classical RK4 with `substeps` steps per sample and the analytic input (q'' and q''' from the
/// equation of motion with the analytic u and u'), independent of any fitting code. Samples at
/// t_k = k / sample_rate_hz, k = 0..round(duration_s * sample_rate_hz) - 1. Noise: input channel
/// first, then output.
struct SweepSimulation {
  double natural_frequency_hz = 10.0;
  double damping_ratio = 0.02;
  FrfModel model = FrfModel::kReceptance;
  double gain = 1.0;
  double start_frequency_hz = 1.0;  ///< f0
  double end_frequency_hz = 50.0;   ///< f1 (may be below f0: a downward sweep)
  double duration_s = 10.0;         ///< T
  double sample_rate_hz = 500.0;
  SweepLaw law = SweepLaw::kLinear;
  double input_amplitude = 1.0;
  double input_noise_std = 0.0;
  double output_noise_std = 0.0;
  int substeps = 16;
  std::uint64_t seed = 1;
  /// Channel names; empty: after the model, e.g. receptance "force_n" -> "disp_m", mobility ->
  /// "vel_ms", accelerance -> "accel_ms2", transmissibility "base_accel_ms2" -> "accel_ms2",
  /// base-relative "base_accel_ms2" -> "rel_accel_ms2".
  std::string input_name;
  std::string output_name;
};

/// The simulated sweep (channels: input, output). Invalid parameters (non-finite, f_n <= 0,
/// zeta < 0, frequencies <= 0, duration or sample rate <= 0, substeps < 1, negative noise) give an
/// empty record.
[[nodiscard]] TimeRecord simulate_sweep(const SweepSimulation& simulation);

/// Phase theta(t) of the sweep input (see SweepSimulation), rad.
[[nodiscard]] double sweep_phase_rad(const SweepSimulation& simulation, double time_s) noexcept;

/// Instantaneous frequency f(t) of the sweep input, Hz.
[[nodiscard]] double sweep_frequency_hz(const SweepSimulation& simulation, double time_s) noexcept;

/// One mode of an ambient record: its response to its own white force, scaled to unit rms
/// displacement, seen by each channel with the factor shape[c] (the mode shape).
struct AmbientMode {
  double natural_frequency_hz = 10.0;
  double damping_ratio = 0.02;
  std::vector<double> shape{1.0};
};

/// A harmonic tone added to every channel (rotating machinery): amplitude relative to the
/// first channel's response rms.
struct AmbientTone {
  double frequency_hz = 0.0;
  double relative_amplitude = 1.0;
};

/// A stationary response record: oscillators driven by white noise, sampled exactly (the
/// state transition exp(A dt) and the covariance P - Phi P Phi^T of the noise it adds, P the
/// stationary covariance diag(1, w_n^2) of unit-rms displacement), started in the stationary
/// state, plus white measurement noise of noise_relative times each channel's response rms.
struct AmbientSimulation {
  std::vector<AmbientMode> modes{AmbientMode{}};
  Quantity quantity = Quantity::kDisplacement;  ///< displacement or velocity
  double sample_rate_hz = 200.0;
  std::size_t samples = 20000;
  double noise_relative = 0.01;
  std::vector<AmbientTone> tones;
  std::uint64_t seed = 1;
};

/// The simulated ambient record (channels "ch1", "ch2", ...: as many as the first mode's shape).
/// Invalid parameters (zeta outside (0, 1), f_n <= 0, acceleration, shapes of different sizes)
/// give an empty record.
[[nodiscard]] TimeRecord simulate_ambient(const AmbientSimulation& simulation);

}  // namespace sdofid
