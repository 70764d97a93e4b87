// Impact testing: the hammer's pulse in a force channel, and the force and exponential windows
// of an impact FRF (issue 21, item 2).
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace sdofid {

/// The largest one-signed pulse of a signal.
struct Pulse {
  std::size_t start = 0;  ///< first sample of the pulse
  std::size_t end = 0;    ///< one past its last sample
  std::size_t peak = 0;   ///< its largest excursion
  double baseline = 0.0;  ///< the signal's median (the force channel's offset)
  double height = 0.0;    ///< x[peak] - baseline (signed)
  double noise_std = 0.0; ///< 1.4826 x the median absolute deviation from the baseline
  /// Of the energy above the noise, sum (x - baseline)^2 - noise_std^2, the fraction within the
  /// pulse and its guard (see find_pulse): near 1 for a hammer's hit.
  double energy_fraction = 0.0;
  /// No sample outside the pulse and its guard departs from the baseline by more than 10 % of
  /// the height: a single hit, then quiet.
  bool quiet = false;
};

/// The run of samples around the largest |x - median| that keep its sign and exceed 10 % of it,
/// and the guard after it (as long as the pulse, plus 8 samples: the ringing an anti-alias
/// filter adds to a short pulse). nullopt when the signal is constant, shorter than 16 samples,
/// or the run is longer than max(4 samples, 5 % of the record, 20 ms): no hammer pulse.
[[nodiscard]] std::optional<Pulse> find_pulse(std::span<const double> x, double sample_rate_hz);

/// True for a hammer's pulse: a pulse, quiet elsewhere, holding at least 80 % of the energy
/// above the noise.
[[nodiscard]] bool is_impact_pulse(const Pulse& pulse) noexcept;

/// The samples of the pulse and its guard, and the half-cosine tapers either side of them.
/// `pre` and `post` extend the kept part (samples); each taper is `taper` samples.
struct ForceWindowOptions {
  std::size_t pre = 2;
  std::size_t post = 0;  ///< 0: the guard of find_pulse
  std::size_t taper = 4;
};

/// The force window of impact testing: x - baseline kept over the pulse (with the margins of
/// `options`), tapered to zero by half-cosines, zero elsewhere (the force channel's noise
/// between hits would otherwise enter the FRF as input noise).
[[nodiscard]] std::vector<double> force_window(std::span<const double> x, const Pulse& pulse,
                                               const ForceWindowOptions& options = {});

/// w_k = exp(-rate (k - origin) / fs) for every sample k: the exponential window. Applied to
/// force and response alike, the windowed response is the convolution of the windowed force
/// with h(t) e^{-rate t}, whose every pole lambda moves to lambda - rate: the damping it adds,
/// Delta(zeta w_n) = rate, is removed exactly by remove_window_damping.
[[nodiscard]] std::vector<double> exponential_window(std::size_t n, std::size_t origin,
                                                     double rate_per_s, double sample_rate_hz);

/// The pole before the exponential window: sigma = zeta' w' - rate, w_d = w' sqrt(1 - zeta'^2)
/// unchanged (THEORY.md section 1: lambda = -zeta w_n + i w_d), w_n = sqrt(sigma^2 + w_d^2),
/// zeta = sigma / w_n. Returns {f_n, zeta}; zeta <= 0 when the window's rate exceeds the
/// fitted decay rate.
struct WindowCorrected {
  double natural_frequency_hz = 0.0;
  double damping_ratio = 0.0;
};
[[nodiscard]] WindowCorrected remove_window_damping(double fitted_frequency_hz,
                                                    double fitted_damping_ratio,
                                                    double rate_per_s) noexcept;

}  // namespace sdofid
