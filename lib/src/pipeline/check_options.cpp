#include "pipeline/check_options.hpp"

#include <cmath>
#include <cstdio>

namespace sdofid::detail {
namespace {

std::string g(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string band_text(const Band& b) { return "the band " + g(b.low_hz) + ":" + g(b.high_hz) + " Hz"; }

std::unexpected<Error> band_error(const Band& b, const std::string& why, const std::string& src) {
  return make_error(ErrorCode::kInvalidArgument, "band: " + band_text(b) + " " + why, src);
}

// Edges finite and low < high (both record kinds).
Expected<void> check_band_edges(const Band& b, const std::string& src) {
  if (!std::isfinite(b.low_hz) || !std::isfinite(b.high_hz)) {
    return band_error(b, "has an edge that is not a finite number", src);
  }
  if (!(b.low_hz < b.high_hz)) return band_error(b, "is empty: it needs low < high", src);
  return {};
}

}  // namespace

Expected<void> check_common_options(const IdentifyOptions& o, const std::string& source) {
  if (o.mass_kg && !(std::isfinite(*o.mass_kg) && *o.mass_kg > 0.0)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "mass: " + g(*o.mass_kg) + " kg is not a positive finite number", source);
  }
  if (o.max_iterations < 1) {
    return make_error(ErrorCode::kInvalidArgument,
                      "max_iterations: " + std::to_string(o.max_iterations) +
                          " is not a positive number of iterations",
                      source);
  }
  return {};
}

Expected<void> check_options(const IdentifyOptions& o, const TimeRecord& record) {
  const std::string& src = record.source;
  const double fs = record.sample_rate_hz;
  if (!(fs >= kMinSampleRateHz && fs <= kMaxSampleRateHz)) {
    return make_error(ErrorCode::kMalformedInput,
                      "sample rate: " + g(fs) + " Hz (a time step of " + g(1.0 / fs) +
                          " s) is outside the range the fits handle, " + g(kMinSampleRateHz) +
                          " .. " + g(kMaxSampleRateHz) + " Hz",
                      src);
  }
  if (o.band) {
    const Band& b = *o.band;
    if (auto e = check_band_edges(b, src); !e) return e;
    if (b.low_hz < 0.0) return band_error(b, "starts below 0 Hz", src);
    if (b.low_hz >= fs / 2.0) {
      return band_error(b, "starts at or above the Nyquist frequency " + g(fs / 2.0) + " Hz",
                        src);
    }
    const double duration = record.time_s.empty() ? 0.0 : record.time_s.back() - record.time_s.front();
    const double resolution = 1.0 / duration;
    if (duration > 0.0 && b.high_hz - b.low_hz < resolution) {
      return band_error(b, "is narrower than the record's frequency resolution 1 / T = " +
                               g(resolution) + " Hz (T = " + g(duration) + " s)",
                        src);
    }
  }
  return check_common_options(o, src);
}

Expected<void> check_options(const IdentifyOptions& o, const FrfRecord& frf) {
  if (o.band) {
    if (auto e = check_band_edges(*o.band, frf.source); !e) return e;
  }
  return check_common_options(o, frf.source);
}

}  // namespace sdofid::detail
