// random_decrement: level- and zero-crossing triggered averages (random_decrement.hpp).
#include "sdofid/estimators/random_decrement.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace sdofid {
namespace {

bool triggers_at(RdTrigger trigger, double a, double b, double level) {
  if (trigger == RdTrigger::kZeroUpCrossing) return a < 0.0 && b >= 0.0;
  return (a < level && b >= level) || (a > level && b <= level);
}

}  // namespace

Expected<RandomDecrementSignature> random_decrement(std::span<const double> x,
                                                    double sample_rate_hz,
                                                    const RandomDecrementOptions& o) {
  const std::size_t len = o.signature_samples, n = x.size();
  if (len < 4 || o.blocks < 1 || !(sample_rate_hz > 0.0)) {
    return make_error(ErrorCode::kInvalidArgument, "random decrement: bad options");
  }
  if (n < 2 * len) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "random decrement: the record is shorter than two signatures");
  }
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(n);
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  RandomDecrementSignature s;
  s.record_std = std::sqrt(ss / static_cast<double>(n));
  s.level = o.trigger == RdTrigger::kLevelCrossing ? o.level_std * s.record_std : 0.0;
  s.block_count = o.blocks;
  s.block_sums.assign(o.blocks * len, 0.0);
  s.block_triggers.assign(o.blocks, 0);
  const std::size_t last = n - len;  // the last trigger sample with a whole segment
  const double level = s.level + mean;
  const double zero = mean;
  for (std::size_t i = 1; i <= last; ++i) {
    const bool hit = o.trigger == RdTrigger::kZeroUpCrossing
                         ? triggers_at(o.trigger, x[i - 1] - zero, x[i] - zero, 0.0)
                         : triggers_at(o.trigger, x[i - 1], x[i], level);
    if (!hit) continue;
    const std::size_t b = std::min(o.blocks - 1, i * o.blocks / (last + 1));
    double* sum = s.block_sums.data() + b * len;
    for (std::size_t j = 0; j < len; ++j) sum[j] += x[i + j] - mean;
    ++s.block_triggers[b];
    ++s.triggers;
  }
  if (s.triggers < 2 * o.blocks) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "random decrement: only " + std::to_string(s.triggers) + " triggers");
  }
  std::vector<std::size_t> all(o.blocks);
  std::iota(all.begin(), all.end(), 0);
  s.values = resampled_signature(s, all);
  s.time_s.resize(len);
  for (std::size_t j = 0; j < len; ++j) s.time_s[j] = static_cast<double>(j) / sample_rate_hz;
  return s;
}

std::vector<double> resampled_signature(const RandomDecrementSignature& s,
                                        std::span<const std::size_t> picks) {
  const std::size_t len = s.block_count == 0 ? 0 : s.block_sums.size() / s.block_count;
  std::vector<double> v(len, 0.0);
  std::size_t count = 0;
  for (std::size_t b : picks) {
    if (b >= s.block_count) continue;
    const double* sum = s.block_sums.data() + b * len;
    for (std::size_t j = 0; j < len; ++j) v[j] += sum[j];
    count += s.block_triggers[b];
  }
  if (count > 0) {
    for (double& e : v) e /= static_cast<double>(count);
  }
  return v;
}

}  // namespace sdofid
