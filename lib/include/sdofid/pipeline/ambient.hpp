// The ambient route: the response of a structure to broadband excitation nobody measured
// (wind, traffic, flow, its own operation). No decay, no impact, no force channel.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "sdofid/core/record.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid {

/// Whether a channel looks like stationary random response, and the numbers that decided it.
struct StationarityTest {
  bool stationary = false;
  /// rms of the loudest of kStationarityBlocks consecutive blocks over the median block's: a
  /// decay or an impact concentrates its energy in a few blocks.
  double loudest_block_ratio = kNaN;
  /// (loudest - median block rms) / (1.4826 x median absolute deviation of the block rms): a
  /// short decay in a long noisy record is an outlier among the blocks.
  double loudest_block_sigmas = kNaN;
  /// rms of the quietest block over the median block's: a decay ends in noise.
  double quietest_block_ratio = kNaN;
  /// Kendall's tau of the block rms against the block index: -1 for a decay that rings
  /// through the record.
  double block_trend_tau = kNaN;
  /// rms of the last quarter over the first quarter's: a trend.
  double trend_ratio = kNaN;
  /// E[x^4] / E[x^2]^2 of the mean-removed record: 3 for Gaussian response, 1.5 for a sine
  /// (a slowly decaying free vibration), far above 3 for impacts.
  double kurtosis = kNaN;
  std::string reason;  ///< why not stationary (empty when stationary)
};

/// The "no decay here" test: a channel is stationary response when its energy is spread over
/// the record (every block's rms within a factor kStationaryBlockRatio of the median block's,
/// the loudest no outlier: within kOutlierRobustSigmas robust std of the median or 20 % of it,
/// the block rms not falling block after block: Kendall's tau above kFallingTau,
/// the last quarter's within that factor of the first's) and its amplitude distribution is
/// Gaussian-like (kurtosis in [kMinStationaryKurtosis, kMaxStationaryKurtosis]). Short records
/// (fewer than 64 samples a block) are never taken for stationary.
[[nodiscard]] StationarityTest classify_stationarity(std::span<const double> x);

/// Options of identify_ambient beyond IdentifyOptions.
struct AmbientOptions {
  /// Random-decrement block-bootstrap replicates (seeded: the same record gives the same std).
  std::size_t bootstrap_replicates = 200;
};

/// Ambient (operational) identification of `channels` of a record (THEORY.md has no section
/// for it; the equations and their sources are cited in the comments and in fit/psd_fit.hpp):
/// - spectral: the whole-record periodogram, the oscillator's output spectrum to a white
///   input plus a noise floor fitted by its Whittle likelihood (fit_output_spectrum), std from
///   the Fisher information; harmonic lines (sharp lines on the bell) found, left out, named;
/// - random decrement: level-crossing signature (trigger level sqrt(2) sigma) fitted with
///   fit_free_decay, std by a block bootstrap over the record's blocks;
/// - several channels: FDD (first singular value of Welch's cross-spectral matrix) finds the
///   modes, and each channel is identified on its own (`channels`).
/// The recommended estimate has the smaller damping std; the estimates disagreeing by more
/// than kDisagreementSigmas combined std make the status suspect. A record shorter than
/// kSuspectCorrelationTimes correlation times 1 / (zeta w_n) is suspect, shorter than
/// kRefuseCorrelationTimes refused; the message says how long a record would do.
[[nodiscard]] Expected<Identification> identify_ambient(const TimeRecord& record,
                                                        std::span<const std::size_t> channels,
                                                        const IdentifyOptions& options = {},
                                                        const AmbientOptions& ambient = {});

}  // namespace sdofid
