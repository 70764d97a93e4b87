#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace sdofid {

/// A local extremum of a sampled signal, located between samples.
struct Peak {
  std::size_t index = 0;  ///< sample nearest to the extremum
  double time_s = 0.0;    ///< interpolated time of the extremum
  double value = 0.0;     ///< interpolated value, measured from the baseline (signed)
};

struct PeakOptions {
  /// Equilibrium line the peaks are measured from (THEORY.md section 3: remove the offset first):
  /// baseline + baseline_slope_per_s (t - t_0), t_0 the first sample's time.
  double baseline = 0.0;
  /// Hysteresis of the zero-crossing detector that splits the record into half-cycles, in the
  /// signal's units; a few noise standard deviations keeps noise from making spurious cycles.
  double hysteresis = 0.0;
  /// Slope of the equilibrium line (a drifting sensor), signal units per second.
  double baseline_slope_per_s = 0.0;
  /// Refine the extremum of a lobe of at least 12 samples by the least-squares parabola
  /// through the samples within a sixth of the lobe (+-30 deg of phase) of it, not through
  /// three. For noisy records sampled many times a period: there noise moves the largest sample
  /// and a three-point vertex by far more than this fit's own error, a height low by
  /// 3 a^4 / 840 of the amplitude (a = pi / 6: 2.7e-4) and a time shifted by the envelope's
  /// tilt of the crest (8e-5 of the period at zeta = 0.01), the same for every peak, so that
  /// their ratios and spacings keep it out.
  bool crest_fit = false;
};

/// One extremum per half-cycle: the record is split at crossings of the baseline
/// (with hysteresis), the largest |x - baseline| of each lobe is taken and refined by the
/// parabola through it and its two neighbours (sub-sample time and value), or through the
/// samples around it (PeakOptions::crest_fit).
/// Positive lobes give maxima (value > 0), negative lobes minima (value < 0), in time order.
[[nodiscard]] std::vector<Peak> find_half_cycle_peaks(std::span<const double> time_s,
                                                      std::span<const double> x,
                                                      const PeakOptions& options = {});

}  // namespace sdofid
