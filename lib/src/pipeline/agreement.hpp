// Private: do several estimates of one pole agree (the hits of a record, the channels of a
// multi-response record, the FRFs of a table)? Shared by hits.cpp, identify_multi.cpp and
// identify_frfs.cpp.
#pragma once

#include <string>
#include <vector>

#include "sdofid/pipeline/identify.hpp"

namespace sdofid::detail {

/// Wilson-Hilferty: the quantile of chi^2 with k degrees of freedom whose normal quantile is z.
[[nodiscard]] double chi2_quantile(double k, double z) noexcept;
/// The normal 0.999 quantile: chi^2 tests of agreement reject at 0.1 %.
inline constexpr double kZ999 = 3.0902;
/// Channels whose estimates differ by more than this many combined standard errors disagree
/// (3: a pair of consistent estimates differs by more about 0.3 % of the time).
inline constexpr double kDisagreeSigmas = 3.0;

/// An inverse-variance weighted mean, its chi^2 about it, and its std widened by
/// sqrt(chi^2 / dof) where that exceeds 1 (the Birge ratio).
struct Pooled {
  double value = kNaN, std = kNaN, chi2 = 0.0;
};
[[nodiscard]] Pooled pool(const std::vector<double>& values, const std::vector<double>& stds);

/// One warning per pair of channels whose dominant modes (ChannelResult::estimate) differ by
/// more than kDisagreeSigmas combined standard errors in f_n or zeta, naming both.
[[nodiscard]] std::vector<std::string> disagreements(const std::vector<ChannelResult>& channels);

}  // namespace sdofid::detail
