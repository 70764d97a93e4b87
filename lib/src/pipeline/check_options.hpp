// IdentifyOptions checked at the library's entry (identify_free_decay, identify_sweep,
// identify_frf) against what the record can hold, before any value enters the pipeline: a
// value outside it is an Error (kInvalidArgument) that names the option.
#pragma once

#include <string>

#include "sdofid/core/error.hpp"
#include "sdofid/core/record.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid::detail {

/// The sample rates a time record may have: the free-decay fit gives the same answer (f_n / fs
/// and zeta to 1e-9 relative) for the sample record decay_light.csv with its time axis scaled
/// to time steps from 1e-12 s up to 1e100 s; at 1e-14 s absolute tolerances move zeta by
/// 1e-3 relative, and at 1e-200 s or 1e200 s the model overflows (a fit that did not converge
/// reported R^2 = 1.012). Real records lie far inside: 1e-12 Hz is a sample every 31 700 years,
/// 1e12 Hz ten times the fastest digitisers.
inline constexpr double kMinSampleRateHz = 1e-12;
inline constexpr double kMaxSampleRateHz = 1e12;

/// Record and options for a time record (free decay, sweep), after its sample rate has been
/// checked (finite, > 0): the sample rate within [kMinSampleRateHz, kMaxSampleRateHz]
/// (kMalformedInput, "sample rate: ..."); the band's edges finite with 0 <= low < high, low below the Nyquist frequency
/// fs / 2, and the band at least the record's frequency resolution 1 / T wide (T = t_last - t_0:
/// no narrower band can be told apart in the record; a narrower one made the band-pass
/// filter's settling time, in samples, overflow its integer); then the common checks.
[[nodiscard]] Expected<void> check_options(const IdentifyOptions& options, const TimeRecord& record);

/// Options for an FRF: the band's edges finite with low < high; then the common checks.
[[nodiscard]] Expected<void> check_options(const IdentifyOptions& options, const FrfRecord& frf);

/// The checks every record shares: mass_kg, when given, finite and > 0; max_iterations >= 1.
[[nodiscard]] Expected<void> check_common_options(const IdentifyOptions& options,
                                                  const std::string& source);

}  // namespace sdofid::detail
