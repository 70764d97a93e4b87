// Private: the stages of the free-decay route (identify_free_decay, identify_decay.cpp), each a
// function with a typed input and output, for other time-record routes to reuse. The stages, in
// the order identify_free_decay runs them (THEORY.md sections 2, 3 and 7):
//
//   decay_signal      TimeRecord, channel, band      -> DecaySignal     (analysed signal, equilibrium line)
//   decay_spectrum    DecaySignal                     -> DecaySpectrum   (dominant mode, noise floor)
//   decay_start       DecaySignal, DecaySpectrum      -> DecayStart      (pre-trigger, clipping, filter settling)
//   weaker_modes      DecaySpectrum                   -> SpectralModes   (nuisance modes, harmonics)
//   decay_peaks       ... DecayStart, SpectralModes   -> DecayPeaks      (half-cycle peaks, log decrement)
//   decay_window      ... DecayPeaks                  -> DecayWindow     (the analysed window, and why it ends)
//   start_values      DecayWindow, DecayPeaks         -> DecayStartValues (initial f_n, zeta, drift, and from what)
//   time_fit          DecayWindow, DecayStartValues   -> TimeFit         (Ceres fit, retry, residual modes)
//   qualify_decay     DecayWindow, TimeFit            -> errors / warnings (is there a decay at all?)
//   decay_estimates   all of the above                -> Identification::estimates, recommended
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sdofid/core/error.hpp"
#include "sdofid/dsp/peaks.hpp"
#include "sdofid/dsp/spectrum.hpp"
#include "sdofid/estimators/log_decrement.hpp"
#include "sdofid/fit/decay_fit.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid::detail {

/// The fewest samples a free decay is analysed from (and the least a window keeps, times 4).
inline constexpr std::size_t kMinDecaySamples = 16;
/// The size of the subsets the start-value scans, the profile interval and the drift check fit:
/// 2^12 samples, the size of the decay fit's own Ceres subset (kDirectFitSamples in
/// decay_fit.cpp), so that each costs about one direct fit, O(1) for long records.
inline constexpr std::size_t kProfileSubsetSamples = std::size_t{1} << 12;
/// The most samples a spectrum of the decay is taken from (the first look and the residual's):
/// 2^16, enough to find modes and the noise floor, O(1) for long records.
inline constexpr std::size_t kDecaySpectrumSamples = std::size_t{1} << 16;

/// y = a + b (t - t0): the equilibrium line of a record.
struct LineFit {
  double a = 0.0, b = 0.0;
};

/// Stage 1 (THEORY.md section 2: the response about its equilibrium): the analysed signal and
/// its equilibrium line. The deviation from the line is computed where needed, so a long record
/// is not copied (peak memory stays near the record's own size). Move-only: `x` may view
/// `filtered`.
struct DecaySignal {
  std::span<const double> t;       ///< the record's times (n samples)
  std::span<const double> record;  ///< the record's values (clipping is judged on these)
  std::span<const double> x;       ///< the analysed signal: the record, or `filtered`
  std::vector<double> filtered;    ///< the band-passed record (only with a band)
  double sample_rate_hz = 0.0;
  LineFit line;
  double band_edge_hz = 0.0;  ///< the band-pass filter's transition width; 0 without a band

  DecaySignal() = default;
  DecaySignal(const DecaySignal&) = delete;
  DecaySignal& operator=(const DecaySignal&) = delete;
  DecaySignal(DecaySignal&&) = default;  // a moved vector keeps its buffer: `x` stays valid
  DecaySignal& operator=(DecaySignal&&) = default;

  std::size_t size() const { return x.size(); }
  double equilibrium(std::size_t i) const { return line.a + line.b * (t[i] - t[0]); }
  double deviation(std::size_t i) const { return x[i] - equilibrium(i); }
  /// deviation(i) for i in [from, to).
  std::vector<double> detrended(std::size_t from, std::size_t to) const;
};

/// Stage 2 (THEORY.md section 3, and the noise of section 7): the spectrum of (at most)
/// kDecaySpectrumSamples from the first large excursion on.
struct DecaySpectrum {
  Spectrum spectrum;
  std::vector<SpectralPeak> peaks;  ///< strongest first
  double floor = 0.0;               ///< median magnitude
  double noise_std = 0.0;           ///< sigma, from the floor
  double dominant_hz = kNaN;        ///< f_d of the largest peak; NaN when it is no resonance
  std::size_t first_large = 0;      ///< first sample within 80 % of the largest excursion
  double segment_duration_s = 0.0;  ///< the spectrum's time span
};

/// Stage 3: where the free decay starts, and what was skipped before it.
struct DecayStart {
  std::size_t index = 0;            ///< k0
  std::size_t quiet_end = 0;        ///< end of the last quiet pre-trigger stretch (0: none)
  std::size_t clipped_samples = 0;  ///< equal (clipped) samples skipped after it
  std::size_t filter_settling = 0;  ///< samples skipped for the band-pass filter's start
  double amplitude = 0.0;           ///< |deviation| at the start
};

/// Stage 4: weaker modes and harmonics in the spectrum (nuisance modes unless a band isolates
/// the mode), and the band that isolates the dominant mode from them.
struct SpectralModes {
  std::vector<ModeGuess> extra;  ///< at most 2
  double harmonic = 0.0;         ///< order of a harmonic of f_d in the spectrum (0: none)
  /// The dominant spectral peak's magnitude (a harmonic stands far below it; +inf: unknown).
  double dominant_magnitude = std::numeric_limits<double>::infinity();
  double isolate_low_hz = 0.0, isolate_high_hz = 0.0;
};

/// Stage 5 (THEORY.md section 3): half-cycle peaks over the decay's extent and their log
/// decrement.
struct DecayPeaks {
  std::size_t search_end = 0;  ///< the decay's extent: peaks are searched in [start, search_end)
  bool isolated = false;       ///< peaks taken on a band-passed signal around the dominant mode
  double hysteresis = 0.0;
  std::vector<Peak> peaks;  ///< those well above the noise
  Expected<LogDecrementResult> log_decrement = LogDecrementResult{};
};

/// Stage 6: the analysed window, and which rule ended it.
struct DecayWindow {
  enum class End {
    kRecordEnd,        ///< the record's end
    kEnvelopeInNoise,  ///< the slowest envelope the peaks allow falls to 0.3 noise std
    kFlatTail,         ///< no oscillation: a long flat tail cut
    kBeforeNewEvent,   ///< a period before a new excursion beyond 6 noise std (a second hit)
    kShortWindow,      ///< run on to kProfileSubsetSamples from the start (a short window
                       ///< saves no time and loses information)
  };
  std::size_t begin = 0, end = 0;  ///< [k0, k_end) of the record
  std::span<const double> t, x;
  End ended_by = End::kRecordEnd;
};

/// Stage 7: the time fit's start, and where it came from.
struct DecayStartValues {
  enum class Source {
    kLogDecrementProfileScan,  ///< the log decrement, refined on the profile (oscillating)
    kProfileGrid,              ///< a coarse grid of the profile (no usable decrement)
  };
  bool oscillating = false;  ///< >= 2 cycles with a decrement zeta below 0.6
  bool fit_drift = false;
  ModeGuess initial;
  Source source = Source::kProfileGrid;
};

/// Stage 8: the recommended time fit with its final options (the extra modes it carries).
struct TimeFit {
  DecayFitResult result;
  DecayFitOptions options;
  bool restarted_from_grid = false;  ///< the first fit wandered off; the grid start fitted better
  std::size_t residual_modes = 0;    ///< weaker modes the residual's spectrum added
};

// The stages (identify_decay.cpp). `source` names the record in errors; `warnings` are
// appended to, in the order the report prints them.
Expected<DecaySignal> decay_signal(const TimeRecord& rec, std::size_t channel,
                                   const IdentifyOptions& opt);
DecaySpectrum decay_spectrum(const DecaySignal& sig, const IdentifyOptions& opt);
Expected<DecayStart> decay_start(const DecaySignal& sig, const DecaySpectrum& spec,
                                 const IdentifyOptions& opt, const std::string& source,
                                 std::vector<std::string>& warnings);
SpectralModes weaker_modes(const DecaySpectrum& spec, double fs, const IdentifyOptions& opt);
DecayPeaks decay_peaks(const DecaySignal& sig, const DecaySpectrum& spec, const DecayStart& start,
                       const SpectralModes& modes, const IdentifyOptions& opt);
DecayWindow decay_window(const DecaySignal& sig, const DecaySpectrum& spec,
                         const DecayStart& start, const DecayPeaks& peaks);
DecayStartValues start_values(const DecayWindow& w, const DecaySignal& sig,
                              const DecaySpectrum& spec, const DecayPeaks& peaks,
                              SpectralModes& modes, const IdentifyOptions& opt);
Expected<TimeFit> time_fit(const DecayWindow& w, double fs, const DecayStartValues& start,
                           const SpectralModes& modes, const IdentifyOptions& opt,
                           const std::string& source);
std::optional<std::string> frequency_drift_warning(const DecayWindow& w, double fs,
                                                   const TimeFit& fit);
Expected<void> qualify_decay(const DecayWindow& w, double fs, const DecayFitResult& f,
                             const std::string& source, std::vector<std::string>& warnings);

}  // namespace sdofid::detail
