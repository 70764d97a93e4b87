// Private: the stages of the FRF route (identify_frf, identify_frf.cpp), each a function with a
// typed input and output, for other frequency-domain routes (the sweep's estimated FRF, several
// FRFs of one test) to reuse. In the order identify_frf runs them (THEORY.md sections 4-5):
//
//   frf_lines        FrfRecord                  -> FrfLines      (checked table, |H|, first line > 0 Hz)
//   frf_band         FrfLines, AutoBand         -> FrfBand       (the resonance's band, and how chosen)
//   frf_start        FrfLines, FrfBand          -> FrfStart      (peak pick, half power: the fit's start)
//   frf_fit_stage    FrfBand, FrfStart          -> FrfFitStage   (Ceres fit, alternate start, conjugate,
//                                                                 residual terms, real gain)
//   resonance_test   FrfFitStage                -> error or nothing (is there a resonance at all?)
//   frf_fit_estimate FrfFitStage                -> Estimate + warnings
//   recommend        Identification::estimates  -> the recommended estimate, and why
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sdofid/core/error.hpp"
#include "sdofid/estimators/half_power.hpp"
#include "sdofid/fit/frf_fit.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid::detail {

/// The fewest lines a resonance's band may hold (fewer: refused).
inline constexpr std::size_t kMinFrfLines = 7;

/// The checked FRF table and what every stage reads of it.
struct FrfLines {
  const FrfRecord* frf = nullptr;
  std::vector<double> magnitude;  ///< |H|, or |Re H| without phase
  std::size_t positive = 0;       ///< the first line above 0 Hz (DC lines are never used)
  std::size_t size() const { return magnitude.size(); }
};

/// How the band is chosen without IdentifyOptions::band: around the peak (and bandwidth) of
/// |H|, or of its 5-line average; or the whole table.
enum class AutoBand { kHighestLine, kFiveLineAverage, kWholeTable };

/// Stage 1: the resonance's band, lines [first, last).
struct FrfBand {
  enum class Source {
    kOption,      ///< IdentifyOptions::band
    kAroundPeak,  ///< the dominant peak +- 4 half-power bandwidths, cut at other peaks
    kWholeTable,  ///< the whole table (a last look at a short one)
  };
  std::size_t first = 0, last = 0;
  Band band;
  Source source = Source::kOption;
  AutoBand how = AutoBand::kHighestLine;
  double noise_std = 0.0;      ///< per real component, from second differences of H
  std::size_t peak_line = 0;   ///< the dominant (most prominent) peak's line
  std::size_t size() const { return last - first; }
};

/// Stage 2 (THEORY.md section 5): peak picking and the half-power band, and the fit's start.
struct FrfStart {
  enum class Source {
    kHalfPowerExact,   ///< the exact half-power inversion of the shape
    kHalfPowerApprox,  ///< eq. 105 (no exact inversion)
    kLineBandwidth,    ///< the line-level half-power band (no half-power estimate)
  };
  PeakPick peak;
  Expected<HalfPowerResult> half_power = HalfPowerResult{};
  double natural_frequency_hz = kNaN, damping_ratio = kNaN;
  Source source = Source::kLineBandwidth;
  std::vector<double> band_average;  ///< 5-line average of |H| over the band
  std::size_t average_top = 0;       ///< its highest line
};

/// Stage 3 (THEORY.md section 4): the Ceres fit of G shape(f / f_n; zeta), and the choices made
/// on the way, in order.
struct FrfFitStage {
  Expected<FrfFitResult> fit = FrfFitResult{};
  FrfFitOptions options;
  std::vector<double> noise_std;  ///< per line, from the coherence (empty: unweighted)
  bool alternate_start = false;   ///< the start from the 5-line average fitted better
  bool conjugated = false;        ///< H(-w) fitted better (opposite sign convention)
  bool residual_terms = false;    ///< upper and lower residual terms paid for themselves (BIC)
  bool real_gain = false;         ///< G refitted as real: its phase is within 2.5 std of 0 / 180
  double free_phase_deg = kNaN, free_phase_std_deg = kNaN;  ///< arg G of the complex-gain fit
};

Expected<FrfLines> frf_lines(const FrfRecord& frf, const IdentifyOptions& options);
Expected<FrfBand> frf_band(const FrfLines& lines, const IdentifyOptions& options, AutoBand how);
/// The bands (Hz) of the FRF's other resonances, most prominent first, at most `max_bands`:
/// every peak of |H| outside `skip` whose prominence is at least kOtherModeProminence of the
/// largest peak's and kSignificantSigmas noise std, each with the band the automatic band
/// would give it (band_around_peak: +- 4 half-power widths, cut at the other peaks). Issue 21
/// item 6: every mode of a record.
std::vector<Band> other_peak_bands(const FrfRecord& frf, const IdentifyOptions& options,
                                   const Band& skip, std::size_t max_bands);
/// Errors with `band_suspect` set when |H| is largest at the band's edge.
Expected<FrfStart> frf_start(const FrfLines& lines, const FrfBand& band,
                             const IdentifyOptions& options, Identification& id,
                             bool& band_suspect);
FrfFitStage frf_fit_stage(const FrfLines& lines, const FrfBand& band, const FrfStart& start,
                          const IdentifyOptions& options, std::vector<std::string>& warnings);
/// Is there a resonance at all (an F test of the fit against the band's mean; for an
/// unresolved peak, its highest line against the largest of the band's noise lines)?
Expected<void> resonance_test(const FrfLines& lines, const FrfBand& band, const FrfFitResult& fit,
                              const IdentifyOptions& options);

}  // namespace sdofid::detail
