// Random decrement: the average of a stationary response's segments that start where the
// response meets a trigger condition, a free decay from the trigger's initial condition.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "sdofid/core/error.hpp"

namespace sdofid {

/// The trigger condition of a random-decrement segment.
enum class RdTrigger {
  /// x crosses the level a (up or down): the signature is R_xx(tau) a / sigma^2, a decay from
  /// displacement a at rest (Vandiver, Dunwoody, Campbell & Cook, J. Mech. Des. 104, 1982).
  kLevelCrossing,
  /// x crosses zero upwards: the signature is -R_xx'(tau) times a constant, a decay from rest
  /// position with a positive velocity.
  kZeroUpCrossing,
};

/// Options of random_decrement.
struct RandomDecrementOptions {
  RdTrigger trigger = RdTrigger::kLevelCrossing;
  /// Level-crossing trigger level in standard deviations of x. sqrt(2) minimises the variance
  /// of the signature for a level-crossing trigger (Brincker, Krenk, Kirkegaard & Rytter,
  /// "Identification of dynamical properties from correlation function estimates", Bygningsstatiske
  /// Meddelelser 63, 1992).
  double level_std = 1.4142135623730951;
  /// Samples of each segment (tau = 0 .. (signature_samples - 1) / fs). Must be set (>= 4).
  std::size_t signature_samples = 0;
  /// The record is cut into this many consecutive blocks; each block's segment sum and count
  /// are kept, for the block bootstrap of the signature's uncertainty.
  std::size_t blocks = 32;
};

/// The averaged signature, and the sums of each block (signature = sum of block sums / sum of
/// block counts).
struct RandomDecrementSignature {
  std::vector<double> time_s;     ///< tau, from 0
  std::vector<double> values;     ///< the averaged segments
  std::size_t triggers = 0;       ///< segments averaged
  double level = 0.0;             ///< the trigger level, in the record's units
  double record_std = 0.0;
  std::size_t block_count = 0;
  std::vector<double> block_sums;     ///< block_count x signature_samples, block-major
  std::vector<std::size_t> block_triggers;
};

/// The random-decrement signature of x (its mean removed) with the given trigger. Refused
/// (kNotIdentifiable) with fewer than 2 x blocks triggers.
[[nodiscard]] Expected<RandomDecrementSignature> random_decrement(
    std::span<const double> x, double sample_rate_hz, const RandomDecrementOptions& options);

/// A signature from a resampling of the blocks: sum over `picks` of block sums / their counts.
[[nodiscard]] std::vector<double> resampled_signature(const RandomDecrementSignature& s,
                                                      std::span<const std::size_t> picks);

}  // namespace sdofid
