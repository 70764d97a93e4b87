#pragma once

#include <cstddef>
#include <string>

#include "sdofid/core/error.hpp"
#include "sdofid/core/record.hpp"

namespace sdofid {

/// How bridge_gaps treats missing samples (NaN in a channel: an empty or NaN cell).
struct GapOptions {
  /// Longest run of missing samples filled by linear interpolation between its neighbours. A
  /// convention: linear interpolation over g samples of a sinusoid sampled s times per cycle
  /// errs by up to (pi g / s)^2 / 2 of its amplitude (THEORY.md section 2's free decay is one
  /// such sinusoid under an envelope), so only runs of one or two samples are filled; longer
  /// gaps cut the record and the longest gap-free part is kept.
  std::size_t max_bridged_samples = 0;
  /// A record whose channels miss more than this fraction of their samples is refused.
  double max_gap_fraction = 0.5;
  /// Fewest samples the kept part must hold (the free-decay fit's minimum, identify_free_decay).
  std::size_t min_samples = 16;
};

/// What bridge_gaps did.
struct GapReport {
  std::size_t gap_samples = 0;      ///< missing samples over all channels, before repair
  std::size_t bridged_runs = 0;     ///< runs of at most max_bridged_samples filled
  std::size_t bridged_samples = 0;  ///< samples filled by interpolation
  std::size_t dropped_channels = 0; ///< channels with no sample at all, left out
  bool trimmed = false;             ///< only the longest gap-free part was kept
  std::size_t first_row = 0;        ///< 0-based first row kept of the original record
  std::size_t rows = 0;             ///< rows kept
  std::size_t total_rows = 0;       ///< rows of the original record
  double start_s = 0.0, end_s = 0.0;  ///< time span kept

  [[nodiscard]] bool any() const noexcept { return gap_samples > 0 || dropped_channels > 0; }
  /// One sentence for a warning: what was missing and what was done about it.
  [[nodiscard]] std::string describe() const;
};

/// Repairs the gaps of a record in place: runs of at most max_bridged_samples missing samples
/// with measured neighbours are filled by linear interpolation in time; when longer gaps (or
/// gaps at an end) remain, only the longest stretch of rows where every channel is measured is
/// kept. Channels with no sample at all are dropped. Errors (kMalformedInput): a channel that
/// misses more than max_gap_fraction of its samples, or a kept part shorter than min_samples.
[[nodiscard]] Expected<GapReport> bridge_gaps(TimeRecord& record, const GapOptions& options = {});

}  // namespace sdofid
