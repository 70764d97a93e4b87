// Missing samples of a time record: short runs interpolated, else the longest gap-free part.
#include "sdofid/io/gaps.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sdofid {
namespace {

std::size_t count_nan(const std::vector<double>& v) {
  return static_cast<std::size_t>(std::count_if(v.begin(), v.end(), [](double x) {
    return std::isnan(x);
  }));
}

// Fills the runs of at most `max_run` NaN that have a measured sample on both sides, linearly
// in time; adds what it did to `report`.
void bridge_short_runs(std::vector<double>& v, const std::vector<double>& t, std::size_t max_run,
                       GapReport& report) {
  std::size_t i = 0;
  const std::size_t n = v.size();
  while (i < n) {
    if (!std::isnan(v[i])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && std::isnan(v[j])) ++j;
    if (i > 0 && j < n && j - i <= max_run) {
      const double t0 = t[i - 1], t1 = t[j], v0 = v[i - 1], v1 = v[j];
      for (std::size_t k = i; k < j; ++k) v[k] = v0 + (v1 - v0) * (t[k] - t0) / (t1 - t0);
      ++report.bridged_runs;
      report.bridged_samples += j - i;
    }
    i = j;
  }
}

// The longest run of rows where every channel is measured: (first, count).
std::pair<std::size_t, std::size_t> longest_complete_run(const TimeRecord& r) {
  std::size_t best_first = 0, best = 0, first = 0, run = 0;
  for (std::size_t i = 0; i < r.time_s.size(); ++i) {
    const bool ok = std::none_of(r.channels.begin(), r.channels.end(),
                                 [&](const Channel& c) { return std::isnan(c.values[i]); });
    if (ok) {
      if (run == 0) first = i;
      if (++run > best) best = run, best_first = first;
    } else {
      run = 0;
    }
  }
  return {best_first, best};
}

template <class T>
void keep_rows(std::vector<T>& v, std::size_t first, std::size_t count) {
  v.erase(v.begin() + static_cast<std::ptrdiff_t>(first + count), v.end());
  v.erase(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(first));
}

std::string fmt_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

std::string GapReport::describe() const {
  std::string s = std::to_string(gap_samples) + " missing sample(s) (empty or NaN cells)";
  if (dropped_channels > 0) {
    s += "; " + std::to_string(dropped_channels) + " empty column(s) left out";
  }
  if (bridged_samples > 0) {
    s += "; " + std::to_string(bridged_samples) + " in " + std::to_string(bridged_runs) +
         " short gap(s) filled by linear interpolation";
  }
  if (trimmed) {
    s += "; analysed the longest gap-free part only, t = " + fmt_g(start_s) + " to " +
         fmt_g(end_s) + " s (" + std::to_string(rows) + " of " + std::to_string(total_rows) +
         " samples)";
  }
  return s;
}

Expected<GapReport> bridge_gaps(TimeRecord& record, const GapOptions& options) {
  GapReport report;
  const std::size_t n = record.time_s.size();
  report.total_rows = report.rows = n;
  if (n > 0) report.start_s = record.time_s.front(), report.end_s = record.time_s.back();
  std::erase_if(record.channels, [&](const Channel& c) {
    const bool empty = c.values.size() == n && n > 0 && count_nan(c.values) == n;
    report.dropped_channels += empty;
    return empty;
  });
  for (Channel& c : record.channels) {
    if (c.values.size() != n) continue;
    const std::size_t missing = count_nan(c.values);
    if (missing == 0) continue;
    report.gap_samples += missing;
    if (static_cast<double>(missing) > options.max_gap_fraction * static_cast<double>(n)) {
      return make_error(ErrorCode::kMalformedInput,
                        "channel \"" + c.name + "\" is mostly gaps: " + std::to_string(missing) +
                            " of " + std::to_string(n) + " samples are empty or NaN",
                        record.source);
    }
    bridge_short_runs(c.values, record.time_s, options.max_bridged_samples, report);
  }
  if (report.gap_samples == report.bridged_samples) return report;
  const auto [first, count] = longest_complete_run(record);
  if (count < options.min_samples) {
    return make_error(ErrorCode::kMalformedInput,
                      "no gap-free stretch of " + std::to_string(options.min_samples) +
                          " samples: the longest has " + std::to_string(count),
                      record.source);
  }
  keep_rows(record.time_s, first, count);
  for (Channel& c : record.channels) keep_rows(c.values, first, count);
  report.trimmed = true;
  report.first_row = first;
  report.rows = count;
  report.start_s = record.time_s.front();
  report.end_s = record.time_s.back();
  return report;
}

}  // namespace sdofid
