#pragma once

#include <complex>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "sdofid/model/oscillator.hpp"

namespace sdofid {

/// One measured channel of a time record.
struct Channel {
  std::string name;            ///< header name, or "column N" when the file has no header
  std::size_t file_column = 0; ///< 1-based column in the source file (0: not from a file)
  std::vector<double> values;  ///< NaN marks a gap (a missing sample)
  std::string unit;            ///< as the file states it ("m/s^2", "µm"), "" when it does not
};

/// A sampled time record: a shared time axis and one or more channels.
struct TimeRecord {
  std::string source;             ///< file name (for messages), may be empty
  std::vector<double> time_s;     ///< strictly increasing, in seconds
  double sample_rate_hz = 0.0;    ///< (N - 1) / (t_last - t_first)
  bool time_from_sample_rate = false;  ///< true when there was no time column (t = n / fs)
  double max_time_jitter = 0.0;   ///< max |t_n - (t_0 + n/fs)| * fs: timing jitter in samples
  std::vector<Channel> channels;  ///< the non-time columns, in file order

  [[nodiscard]] std::size_t size() const noexcept { return time_s.size(); }
};

/// A frequency response function table, one complex value per spectral line.
struct FrfRecord {
  std::string source;
  std::string name;                        ///< column (stem) name
  std::vector<double> frequency_hz;        ///< strictly increasing, in Hz
  std::vector<std::complex<double>> response;  ///< H(f); magnitude in real part when !has_phase
  bool has_phase = true;                   ///< false for magnitude-only tables
  std::vector<double> coherence;           ///< empty, or one value in [0, 1] per line
  /// The FRF's shape as the file states it (column names and units of a table, the UFF58
  /// header's data types and units), when it states one; see io/frf_quantity.hpp.
  std::optional<FrfModel> stated_model;
  ModelSource stated_by = ModelSource::kDefault;  ///< kNames (table) or kHeader (UFF)
  std::string stated_evidence;  ///< what says so, for the report: e.g. "unit '(m/s^2)/N'"

  [[nodiscard]] std::size_t size() const noexcept { return frequency_hz.size(); }
};

}  // namespace sdofid
