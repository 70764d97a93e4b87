// Convenience entry points on samples in memory: for programs that acquire or compute a record
// themselves (a DAQ loop, a LabVIEW/MATLAB/Python host) instead of writing it to a file.
#pragma once

#include <complex>
#include <span>
#include <string>

#include "sdofid/core/error.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid {

/// Options of identify_decay_data. Defaults: no band, no mass, drift modelled automatically,
/// 100 iterations, no curves, and the same time-stamp check as a CSV file (0.25 samples).
struct DecayDataOptions {
  IdentifyOptions identify;       ///< band, mass, drift, iteration limit, curves
  std::string name = "response";  ///< channel name reported in Identification::channel
  std::string source;             ///< names the record in messages and in the JSON ("file")
  /// With time stamps: largest accepted deviation from the uniform grid, in samples.
  double max_jitter_samples = 0.25;
};

/// Options of identify_frf_data and identify_frf_magnitude_data.
struct FrfDataOptions {
  IdentifyOptions identify;  ///< band, mass, FRF model (unset: least BIC), iteration limit
  std::string name = "H";    ///< FRF name reported in Identification::channel
  std::string source;        ///< names the record in messages and in the JSON ("file")
};

/// Options of identify_sweep_data.
struct SweepDataOptions {
  IdentifyOptions identify;  ///< band, mass, FRF model of output/input, iteration limit
  /// true: estimate the FRF (H1/H2) and fit it (`sdof-id --frf`); false (default): fit the
  /// oscillator driven by the measured input in the time domain (THEORY.md section 6).
  bool frequency_domain = false;
  std::string input_name = "input";  ///< channel names reported in Identification::channel
  std::string output_name = "output";
  std::string source;                ///< names the record in messages and in the JSON
  double max_jitter_samples = 0.25;  ///< with time stamps, as for DecayDataOptions
};

/// Free decay sampled uniformly at `sample_rate_hz`: t_n = n / fs (THEORY.md sections 2-3).
/// The same numbers as `sdof-id --fs FS` on a one-column file of these samples.
/// Errors: fs not a positive finite number (kInvalidArgument); fewer than 8 samples or a
/// non-finite sample (kMalformedInput, naming its index); then those of identify_free_decay.
/// Thread-safe: independent calls may run concurrently.
[[nodiscard]] Expected<Identification> identify_decay_data(std::span<const double> samples,
                                                           double sample_rate_hz,
                                                           const DecayDataOptions& options = {});

/// Free decay with time stamps in seconds (strictly increasing and uniform within
/// options.max_jitter_samples; fs = (N - 1) / (t_last - t_0), as for a CSV time column).
/// The same numbers as `sdof-id` on a file with these time and sample columns.
/// Errors: sizes differ (kInvalidArgument); then those of to_time_record (with the index
/// of the offending stamp) and of identify_free_decay.
[[nodiscard]] Expected<Identification> identify_decay_data(std::span<const double> time_s,
                                                           std::span<const double> samples,
                                                           const DecayDataOptions& options = {});

/// FRF table H(f) (THEORY.md sections 4-5): frequencies in Hz (>= 0, strictly increasing),
/// complex values, and optionally the coherence per line (empty span: none; values clamped
/// to [0, 1] as for files). The same numbers as `sdof-id` on a frequency_hz,H_re,H_im[,coherence]
/// table. Errors: sizes differ (kInvalidArgument), non-finite values or bad frequencies
/// (kMalformedInput, with the index), then those of identify_frf.
[[nodiscard]] Expected<Identification> identify_frf_data(
    std::span<const double> frequency_hz, std::span<const std::complex<double>> response,
    std::span<const double> coherence = {}, const FrfDataOptions& options = {});

/// Magnitude-only FRF |H(f)| (no phase): the half-power and magnitude fits only
/// (THEORY.md section 5). Otherwise as identify_frf_data.
[[nodiscard]] Expected<Identification> identify_frf_magnitude_data(
    std::span<const double> frequency_hz, std::span<const double> magnitude,
    std::span<const double> coherence = {}, const FrfDataOptions& options = {});

/// Swept-sine input/output record sampled at `sample_rate_hz` (THEORY.md sections 4, 6).
/// The same numbers as `sdof-id --fs FS [--frf]` on a two-column input,output file.
[[nodiscard]] Expected<Identification> identify_sweep_data(std::span<const double> input,
                                                           std::span<const double> output,
                                                           double sample_rate_hz,
                                                           const SweepDataOptions& options = {});

/// Swept-sine input/output record with time stamps in seconds (as identify_decay_data).
[[nodiscard]] Expected<Identification> identify_sweep_data(std::span<const double> time_s,
                                                           std::span<const double> input,
                                                           std::span<const double> output,
                                                           const SweepDataOptions& options = {});

}  // namespace sdofid
