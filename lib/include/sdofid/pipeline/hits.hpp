// Records holding several free decays (hammer hits, plucks): cut, identified one by one, pooled.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "sdofid/core/error.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid {

/// One decay of a record: samples [begin, end).
struct HitSegment {
  std::size_t begin = 0;
  std::size_t end = 0;
};

/// The separate decays of a record. The noise std is 1.4826 MAD of x about its median (the quiet
/// stretches between hits are most of such a record); an event is a run of samples beyond
/// kHitThreshold noise std whose gaps are shorter than kHitGapPeriods periods of the oscillation
/// (the period from the sign changes after the largest excursion); events below kMinHitFraction
/// of the largest are ignored. Each segment runs from a quarter gap before its event's first
/// loud sample to a quarter gap before the next event's. One decay (or none): one segment or none.
[[nodiscard]] std::vector<HitSegment> find_hits(std::span<const double> x, double sample_rate_hz);

/// Noise alone passes 8 std with probability 1e-15 a sample (Gaussian): never in a record.
inline constexpr double kHitThreshold = 8.0;
/// Quiet time that separates two hits, in periods: a decay's own zero crossings leave gaps of
/// half a period below any threshold, its tail several at most.
inline constexpr double kHitGapPeriods = 6.0;
/// Events below a tenth of the largest hit are glitches, not hits (field records vary 3x).
inline constexpr double kMinHitFraction = 0.1;
/// chi^2 consistency of the hits: a warning beyond its 0.999 quantile.
inline constexpr double kHitsChi2Quantile = 0.999;

/// Free decay of record.channels[channel], the entry point of every time record:
/// - options.window_s: only that part of the record;
/// - several hits (find_hits): each is identified (identify_free_decay on its segment) into
///   Identification::hits; the top level is the inverse-variance weighted mean of the ok hits
///   (all hits when fewer than two are ok), its std widened by sqrt(chi^2 / (k - 1)) when that
///   exceeds 1, with a suspicion kHitsDisagree when chi^2 of f_n or zeta exceeds its
///   kHitsChi2Quantile quantile; options.hit picks one hit instead;
/// - one decay: identify_free_decay.
[[nodiscard]] Expected<Identification> identify_decay_record(const TimeRecord& record,
                                                             std::size_t channel,
                                                             const IdentifyOptions& options = {});

}  // namespace sdofid
