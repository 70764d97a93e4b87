// Private: one number as text for tables, summaries and reports.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace sdofid::detail {

/// v in the printf format f (one double conversion); "-" for NaN (no value), "inf" / "-inf"
/// for an infinite one (an unbounded standard error).
inline std::string fmt(const char* f, double v) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// v with `digits` significant digits (printf "%.*g"), as messages and warnings quote numbers;
/// NaN and infinities as printf writes them.
inline std::string significant(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace sdofid::detail
