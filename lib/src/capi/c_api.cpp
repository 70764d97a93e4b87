// The C API (sdofid.h) over the C++ API: argument checks, option and result conversion, and
// the thread-local message/JSON of the last call. Nothing throws across the boundary.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstring>
#include <exception>
#include <limits>
#include <new>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sdofid.h"
#include "sdofid/pipeline/api.hpp"
#include "sdofid/core/error.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/output/report.hpp"

#ifndef SDOFID_VERSION_STRING
#define SDOFID_VERSION_STRING "unknown"
#endif

namespace {

using sdofid::ErrorCode;
using sdofid::Expected;
using sdofid::Identification;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// reset() treats the result as an array of doubles, and FFIs map it as one.
static_assert(sizeof(sdofid_result) == 28 * sizeof(double), "sdofid_result is 28 doubles");
static_assert(sizeof(sdofid_options) == 4 * sizeof(double) + 6 * sizeof(int32_t));

// The last call's message and JSON, per thread.
struct LastCall {
  std::string error;
  std::string json;
};
LastCall& last() {
  thread_local LastCall state;
  return state;
}

constexpr const char* kMethodNames[] = {
    "other",         "time_fit",      "log_decrement", "log_decrement_regression",
    "spectrum_peak", "frf_fit",       "half_power",    "half_power_exact",
    "peak_pick",     "sweep_time_fit"};
constexpr int kMethodCount = static_cast<int>(std::size(kMethodNames));

int method_code(std::string_view name) {
  for (int i = 1; i < kMethodCount; ++i) {
    if (name == kMethodNames[i]) return i;
  }
  return SDOFID_METHOD_OTHER;
}

int kind_code(std::string_view kind) {
  if (kind == "free_decay") return SDOFID_KIND_FREE_DECAY;
  if (kind == "frf") return SDOFID_KIND_FRF;
  if (kind == "sweep") return SDOFID_KIND_SWEEP;
  if (kind == "impact") return SDOFID_KIND_IMPACT;
  return 0;
}

void reset(sdofid_result* out) {
  if (out == nullptr) return;
  double* d = reinterpret_cast<double*>(out);
  std::fill(d, d + sizeof(sdofid_result) / sizeof(double), kNaN);
  out->kind = out->method = out->estimates = out->warnings = 0.0;
  out->converged = out->valid = out->status = 0.0;
}

void fill(const Identification& id, sdofid_result* out) {
  const sdofid::Estimate& r = id.recommended;
  out->natural_frequency_hz = r.natural_frequency_hz;
  out->natural_frequency_hz_std = r.natural_frequency_hz_std;
  out->damping_ratio = r.damping_ratio;
  out->damping_ratio_std = r.damping_ratio_std;
  out->damped_frequency_hz = r.damped_frequency_hz;
  out->converged = id.fit.converged ? 1.0 : 0.0;
  out->valid = r.valid ? 1.0 : 0.0;
  out->r_squared = id.fit.r_squared;
  out->nrmse = id.fit.nrmse;
  out->residual_rms = id.fit.residual_rms;
  out->iterations = id.fit.iterations;
  out->window_start_s = id.window_start_s;
  out->window_end_s = id.window_end_s;
  out->band_low_hz = id.band ? id.band->low_hz : kNaN;
  out->band_high_hz = id.band ? id.band->high_hz : kNaN;
  out->sample_rate_hz = id.sample_rate_hz;
  out->samples = static_cast<double>(id.samples);
  out->samples_used = static_cast<double>(id.samples_used);
  out->stiffness_n_per_m = id.physical ? id.physical->stiffness_n_per_m : kNaN;
  out->damping_n_s_per_m = id.physical ? id.physical->damping_n_s_per_m : kNaN;
  out->critical_damping_n_s_per_m = id.physical ? id.physical->critical_damping_n_s_per_m : kNaN;
  out->stiffness_n_per_m_std = id.physical ? id.physical->stiffness_std_n_per_m : kNaN;
  out->damping_n_s_per_m_std = id.physical ? id.physical->damping_std_n_s_per_m : kNaN;
  out->kind = kind_code(id.kind);
  out->method = method_code(r.method);
  out->estimates = static_cast<double>(id.estimates.size());
  out->warnings = static_cast<double>(sdofid::displayed_warnings(id).size());
  out->status = id.status == sdofid::Status::kSuspect ? SDOFID_STATUS_SUSPECT : SDOFID_STATUS_OK;
}

int fail(sdofid::Error error) {
  LastCall& l = last();
  l.error = error.to_string();
  l.json = sdofid::error_to_json(error, -1);
  return static_cast<int>(sdofid::exit_code_for(error.code));
}

int fail(ErrorCode code, std::string message) {
  sdofid::Error e;
  e.code = code;
  e.message = std::move(message);
  return fail(std::move(e));
}

// Records the outcome of an identification; the return code of the C function.
int finish(const Expected<Identification>& id, sdofid_result* out) {
  if (!id) return fail(id.error());
  LastCall& l = last();
  l.error.clear();
  l.json = sdofid::to_json(*id, -1);
  fill(*id, out);
  return id->status == sdofid::Status::kSuspect ? SDOFID_SUSPECT : SDOFID_OK;
}

// sdofid_options::model -> IdentifyOptions::model (SDOFID_MODEL_AUTO: unset); an error message
// for an unknown code.
std::optional<std::string> convert_model(int32_t model, sdofid::IdentifyOptions& io) {
  if (model < SDOFID_MODEL_AUTO || model > SDOFID_MODEL_ACCELEROMETER)
    return "unknown model " + std::to_string(model) + " (SDOFID_MODEL_*)";
  static constexpr sdofid::FrfModel kModels[] = {
      sdofid::FrfModel::kReceptance,       sdofid::FrfModel::kMobility,
      sdofid::FrfModel::kAccelerance,      sdofid::FrfModel::kBaseRelative,
      sdofid::FrfModel::kTransmissibility, sdofid::FrfModel::kEccentricMass,
      sdofid::FrfModel::kTransmittedForce, sdofid::FrfModel::kSeismometer,
      sdofid::FrfModel::kAccelerometer};
  if (model != SDOFID_MODEL_AUTO) io.model = kModels[model];
  return std::nullopt;
}

// sdofid_options -> IdentifyOptions; an error message when a field is out of range.
std::optional<std::string> convert(const sdofid_options* o, sdofid::IdentifyOptions& io) {
  if (o == nullptr) return convert_model(SDOFID_MODEL_RECEPTANCE, io);  // as a {0} struct
  const bool no_band = o->band_low_hz == 0.0 && o->band_high_hz == 0.0;
  if (!no_band) {
    if (!(std::isfinite(o->band_low_hz) && std::isfinite(o->band_high_hz) &&
          o->band_low_hz >= 0.0 && o->band_high_hz > o->band_low_hz)) {
      return "the band wants 0 <= band_low_hz < band_high_hz (both 0: no band)";
    }
    io.band = sdofid::Band{o->band_low_hz, o->band_high_hz};
  }
  if (o->mass_kg != 0.0) {
    if (!(std::isfinite(o->mass_kg) && o->mass_kg > 0.0))
      return "mass_kg must be a positive number of kg (0: unknown)";
    io.mass_kg = o->mass_kg;
  }
  if (auto e = convert_model(o->model, io)) return e;
  if (o->drift < -1 || o->drift > 1) return "drift must be -1, 0 (auto) or 1";
  if (o->drift != 0) io.remove_drift = o->drift > 0;
  if (o->max_iterations < 0) return "max_iterations must be positive (0: the default 100)";
  if (o->max_iterations > 0) io.max_iterations = o->max_iterations;
  if (o->uff_block < 0) return "uff_block must be >= 1 (0: the only block)";
  if (o->sample_rate_hz != 0.0 && !(std::isfinite(o->sample_rate_hz) && o->sample_rate_hz > 0.0))
    return "sample_rate_hz must be a positive number of Hz (0: from the time column)";
  return std::nullopt;
}

std::span<const double> span_of(const double* p, std::size_t n) {
  return p == nullptr ? std::span<const double>{} : std::span<const double>(p, n);
}

std::string text(const char* s) {
  return s == nullptr ? std::string() : std::string(s);
}

// Runs one C entry point: resets the result, catches everything.
template <class F>
int guarded(sdofid_result* out, F&& body) noexcept {
  try {
    reset(out);
    if (out == nullptr) return fail(ErrorCode::kInvalidArgument, "the result pointer is NULL");
    return body();
  } catch (const std::bad_alloc&) {
    try {
      return fail(ErrorCode::kInternal, "out of memory");
    } catch (...) {
      return SDOFID_ERROR_INTERNAL;
    }
  } catch (const std::exception& e) {
    try {
      return fail(ErrorCode::kInternal, std::string("unexpected failure: ") + e.what());
    } catch (...) {
      return SDOFID_ERROR_INTERNAL;
    }
  } catch (...) {
    return SDOFID_ERROR_INTERNAL;
  }
}

size_t copy_text(const std::string& s, char* buffer, size_t size) noexcept {
  if (buffer != nullptr && size > 0) {
    const size_t n = std::min(s.size(), size - 1);
    std::memcpy(buffer, s.data(), n);
    buffer[n] = '\0';
  }
  return s.size();
}

}  // namespace

extern "C" {

const char* sdofid_version(void) {
  return SDOFID_VERSION_STRING;
}

int sdofid_abi_version(void) {
  return SDOFID_ABI_VERSION;
}

void sdofid_default_options(sdofid_options* opts) {
  if (opts == nullptr) return;
  *opts = sdofid_options{};
  opts->model = SDOFID_MODEL_RECEPTANCE;
  opts->max_iterations = sdofid::IdentifyOptions{}.max_iterations;
}

int sdofid_identify_decay(const double* samples, size_t n, double sample_rate_hz,
                          const sdofid_options* opts, sdofid_result* out) {
  return guarded(out, [&] {
    if (samples == nullptr && n > 0) return fail(ErrorCode::kInvalidArgument, "samples is NULL");
    sdofid::DecayDataOptions o;
    if (auto e = convert(opts, o.identify)) return fail(ErrorCode::kInvalidArgument, *e);
    return finish(sdofid::identify_decay_data(span_of(samples, n), sample_rate_hz, o), out);
  });
}

int sdofid_identify_decay_with_time(const double* time_s, const double* samples, size_t n,
                                    const sdofid_options* opts, sdofid_result* out) {
  return guarded(out, [&] {
    if ((time_s == nullptr || samples == nullptr) && n > 0)
      return fail(ErrorCode::kInvalidArgument, "time_s or samples is NULL");
    sdofid::DecayDataOptions o;
    if (auto e = convert(opts, o.identify)) return fail(ErrorCode::kInvalidArgument, *e);
    return finish(sdofid::identify_decay_data(span_of(time_s, n), span_of(samples, n), o), out);
  });
}

int sdofid_identify_frf(const double* frequency_hz, const double* real, const double* imag,
                        const double* coherence, size_t n, const sdofid_options* opts,
                        sdofid_result* out) {
  return guarded(out, [&] {
    if ((frequency_hz == nullptr || real == nullptr) && n > 0)
      return fail(ErrorCode::kInvalidArgument, "frequency_hz or real is NULL");
    sdofid::FrfDataOptions o;
    if (auto e = convert(opts, o.identify)) return fail(ErrorCode::kInvalidArgument, *e);
    const auto f = span_of(frequency_hz, n);
    const auto coh = span_of(coherence, n);
    if (imag == nullptr) {
      return finish(sdofid::identify_frf_magnitude_data(f, span_of(real, n), coh, o), out);
    }
    std::vector<std::complex<double>> h(n);
    for (size_t k = 0; k < n; ++k) h[k] = {real[k], imag[k]};
    return finish(sdofid::identify_frf_data(f, h, coh, o), out);
  });
}

int sdofid_identify_sweep(const double* input, const double* output, size_t n,
                          double sample_rate_hz, const sdofid_options* opts, sdofid_result* out) {
  return guarded(out, [&] {
    if ((input == nullptr || output == nullptr) && n > 0)
      return fail(ErrorCode::kInvalidArgument, "input or output is NULL");
    sdofid::SweepDataOptions o;
    if (auto e = convert(opts, o.identify)) return fail(ErrorCode::kInvalidArgument, *e);
    o.frequency_domain = opts != nullptr && opts->frequency_domain != 0;
    return finish(
        sdofid::identify_sweep_data(span_of(input, n), span_of(output, n), sample_rate_hz, o), out);
  });
}

int sdofid_identify_sweep_with_time(const double* time_s, const double* input, const double* output,
                                    size_t n, const sdofid_options* opts, sdofid_result* out) {
  return guarded(out, [&] {
    if ((time_s == nullptr || input == nullptr || output == nullptr) && n > 0)
      return fail(ErrorCode::kInvalidArgument, "time_s, input or output is NULL");
    sdofid::SweepDataOptions o;
    if (auto e = convert(opts, o.identify)) return fail(ErrorCode::kInvalidArgument, *e);
    o.frequency_domain = opts != nullptr && opts->frequency_domain != 0;
    return finish(
        sdofid::identify_sweep_data(span_of(time_s, n), span_of(input, n), span_of(output, n), o),
        out);
  });
}

int sdofid_identify_file(const char* path, const char* column, const char* input,
                         const char* output, const sdofid_options* opts, sdofid_result* out) {
  return guarded(out, [&] {
    if (path == nullptr || *path == '\0')
      return fail(ErrorCode::kInvalidArgument, "the path is NULL or empty");
    sdofid::FileOptions fo;
    if (auto e = convert(opts, fo.identify)) return fail(ErrorCode::kInvalidArgument, *e);
    fo.column = text(column);
    fo.input = text(input);
    fo.output = text(output);
    if (opts != nullptr) {
      if (opts->sample_rate_hz > 0.0) fo.sample_rate_hz = opts->sample_rate_hz;
      if (opts->uff_block > 0) fo.block = static_cast<std::size_t>(opts->uff_block);
      fo.frf = opts->frequency_domain != 0;
    }
    auto id = [&]() -> Expected<Identification> {
      try {
        return sdofid::identify_file(path, fo);
      } catch (const std::bad_alloc&) {
        return sdofid::make_error(ErrorCode::kInternal, "out of memory", path);
      } catch (const std::exception& e) {
        return sdofid::make_error(ErrorCode::kInternal,
                                  std::string("unexpected failure: ") + e.what(), path);
      }
    }();
    if (!id && id.error().file.empty()) id.error().file = path;  // as the CLI reports it
    return finish(id, out);
  });
}

const char* sdofid_last_error(void) {
  try {
    return last().error.c_str();
  } catch (...) {
    return "";
  }
}

const char* sdofid_last_json(void) {
  try {
    return last().json.c_str();
  } catch (...) {
    return "";
  }
}

size_t sdofid_copy_last_error(char* buffer, size_t size) {
  return copy_text(last().error, buffer, size);
}

size_t sdofid_copy_last_json(char* buffer, size_t size) {
  return copy_text(last().json, buffer, size);
}

const char* sdofid_method_name(int method) {
  return method > 0 && method < kMethodCount ? kMethodNames[method] : kMethodNames[0];
}

}  // extern "C"
