// Entry points on samples in memory: build the TimeRecord / FrfRecord a file would give and call
// the identify_* functions, so the numbers are those of `sdof-id` on the equivalent file.
#include "sdofid/pipeline/api.hpp"

#include <cmath>
#include <cstddef>
#include <exception>
#include <new>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sdofid/io/csv.hpp"
#include "sdofid/io/frf.hpp"
#include "sdofid/pipeline/hits.hpp"

namespace sdofid {
namespace {

// A time record needs as many samples as a CSV file (TimeRecordOptions::min_samples).
constexpr std::size_t kMinSamples = TimeRecordOptions{}.min_samples;

std::vector<double> to_vector(std::span<const double> s) {
  return {s.begin(), s.end()};
}

Error error(ErrorCode code, std::string message, const std::string& source) {
  Error e;
  e.code = code;
  e.message = std::move(message);
  e.file = source;
  return e;
}

Error internal_error(const std::string& source, const char* what) {
  return error(ErrorCode::kInternal, std::string("unexpected failure: ") + what, source);
}

// An error raised on the in-memory table: its "line" is 1 + the index and its "column" the
// 1-based array; rewrite both as "name[index]" in the message.
Error relocate(Error e, std::span<const char* const> names) {
  if (e.line > 0 || e.column > 0) {
    std::string where;
    if (e.column > 0 && e.column <= names.size()) where = names[e.column - 1];
    if (e.line > 0) where.append("[").append(std::to_string(e.line - 1)).append("]");
    if (!where.empty()) e.message.append(" (at ").append(where).append(")");
  }
  e.line = 0;
  e.column = 0;
  return e;
}

std::optional<Error> check_finite(std::span<const double> values, const char* name,
                                  const std::string& source) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      return error(ErrorCode::kMalformedInput,
                   std::string(name) + "[" + std::to_string(i) + "] is not a finite number",
                   source);
    }
  }
  return std::nullopt;
}

std::optional<Error> check_size(std::size_t n, std::size_t expected, const char* name,
                                const char* reference, const std::string& source) {
  if (n == expected) return std::nullopt;
  return error(ErrorCode::kInvalidArgument,
               std::string(name) + " has " + std::to_string(n) + " values but " + reference +
                   " has " + std::to_string(expected),
               source);
}

// t_n = n / fs exactly as to_time_record does for a file without a time column.
Expected<TimeRecord> uniform_record(std::size_t n, double fs, const std::string& source) {
  if (!(std::isfinite(fs) && fs > 0.0)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the sample rate must be a positive number of Hz", source);
  }
  if (n < kMinSamples) {
    return make_error(ErrorCode::kMalformedInput,
                      "too few samples for a time record: " + std::to_string(n) + " (at least " +
                          std::to_string(kMinSamples) + " needed)",
                      source);
  }
  TimeRecord rec;
  rec.source = source;
  rec.time_s.resize(n);
  for (std::size_t i = 0; i < n; ++i) rec.time_s[i] = static_cast<double>(i) / fs;
  rec.sample_rate_hz = fs;
  rec.time_from_sample_rate = true;
  return rec;
}

// Time stamps plus channels through to_time_record, the checks and fs of a CSV time column.
Expected<TimeRecord> stamped_record(std::span<const double> time_s,
                                    std::vector<std::pair<std::string, std::span<const double>>> ch,
                                    double max_jitter_samples, const std::string& source) {
  if (auto e = check_finite(time_s, "time_s", source)) return std::unexpected(*e);
  Table table;
  table.source = source;
  table.has_header = true;
  table.first_row_line = 1;  // line = 1 + index, undone by relocate
  table.names.push_back("time_s");
  table.columns.push_back(to_vector(time_s));
  std::vector<const char*> names{"time_s"};
  for (auto& [name, values] : ch) {
    table.names.push_back(name);
    table.columns.push_back(to_vector(values));
    names.push_back(name.c_str());
  }
  TimeRecordOptions to;
  to.max_jitter_samples = max_jitter_samples;
  auto rec = to_time_record(std::move(table), to);
  if (!rec) return std::unexpected(relocate(std::move(rec.error()), names));
  // The names are the caller's labels, not file headers: keep them even if they look like
  // "time" (only column 0 is the time axis, by construction).
  if (rec->channels.size() != ch.size()) {
    return make_error(ErrorCode::kInternal, "time record lost a channel", source);
  }
  return rec;
}

Expected<Identification> decay(Expected<TimeRecord> rec, const DecayDataOptions& o) {
  if (!rec) return std::unexpected(std::move(rec.error()));
  return identify_decay_record(*rec, 0, o.identify);
}

Expected<Identification> frf(std::span<const double> f, std::span<const double> re,
                             std::span<const double> im, std::span<const double> coh,
                             bool magnitude_only, const FrfDataOptions& o) {
  const char* what = magnitude_only ? "magnitude" : "response";
  if (auto e = check_size(re.size(), f.size(), what, "frequency_hz", o.source))
    return std::unexpected(*e);
  if (!coh.empty()) {
    if (auto e = check_size(coh.size(), f.size(), "coherence", "frequency_hz", o.source))
      return std::unexpected(*e);
  }
  if (auto e = check_finite(f, "frequency_hz", o.source)) return std::unexpected(*e);
  if (auto e = check_finite(re, magnitude_only ? "magnitude" : "response.real", o.source))
    return std::unexpected(*e);
  if (auto e = check_finite(im, "response.imag", o.source)) return std::unexpected(*e);
  if (auto e = check_finite(coh, "coherence", o.source)) return std::unexpected(*e);

  // The table of an FRF file: frequency_hz,H_re,H_im[,coherence] or frequency_hz,H_mag[,...].
  Table table;
  table.source = o.source;
  table.has_header = true;
  table.first_row_line = 1;
  std::vector<const char*> names;
  const auto add = [&](const char* header, const char* name, std::span<const double> v) {
    table.names.emplace_back(header);
    table.columns.push_back(to_vector(v));
    names.push_back(name);
  };
  add("frequency_hz", "frequency_hz", f);
  if (magnitude_only) {
    add("H_mag", "magnitude", re);
  } else {
    add("H_re", "response.real", re);
    add("H_im", "response.imag", im);
  }
  if (!coh.empty()) add("coherence", "coherence", coh);
  auto rec = to_frf_record(table, "H");
  if (!rec) return std::unexpected(relocate(std::move(rec.error()), names));
  rec->name = o.name;
  return identify_frf(*rec, o.identify);
}

Expected<Identification> sweep(Expected<TimeRecord> rec, const SweepDataOptions& o) {
  if (!rec) return std::unexpected(std::move(rec.error()));
  return identify_sweep(*rec, 0, 1, o.frequency_domain, o.identify);
}

// Every entry point: no exception leaves the library.
template <class F>
Expected<Identification> guarded(const std::string& source, F&& f) noexcept {
  try {
    return f();
  } catch (const std::bad_alloc&) {
    return std::unexpected(error(ErrorCode::kInternal, "out of memory", source));
  } catch (const std::exception& e) {
    return std::unexpected(internal_error(source, e.what()));
  } catch (...) {
    return std::unexpected(internal_error(source, "unknown exception"));
  }
}

}  // namespace

Expected<Identification> identify_decay_data(std::span<const double> samples, double sample_rate_hz,
                                             const DecayDataOptions& options) {
  return guarded(options.source, [&]() -> Expected<Identification> {
    auto rec = uniform_record(samples.size(), sample_rate_hz, options.source);
    if (!rec) return std::unexpected(std::move(rec.error()));
    if (auto e = check_finite(samples, "samples", options.source)) return std::unexpected(*e);
    rec->channels.push_back(Channel{options.name, 1, to_vector(samples), {}});
    return decay(std::move(rec), options);
  });
}

Expected<Identification> identify_decay_data(std::span<const double> time_s,
                                             std::span<const double> samples,
                                             const DecayDataOptions& options) {
  return guarded(options.source, [&]() -> Expected<Identification> {
    if (auto e = check_size(samples.size(), time_s.size(), "samples", "time_s", options.source))
      return std::unexpected(*e);
    if (auto e = check_finite(samples, "samples", options.source)) return std::unexpected(*e);
    return decay(stamped_record(time_s, {{options.name, samples}}, options.max_jitter_samples,
                                options.source),
                 options);
  });
}

Expected<Identification> identify_frf_data(std::span<const double> frequency_hz,
                                           std::span<const std::complex<double>> response,
                                           std::span<const double> coherence,
                                           const FrfDataOptions& options) {
  return guarded(options.source, [&]() -> Expected<Identification> {
    std::vector<double> re(response.size()), im(response.size());
    for (std::size_t k = 0; k < response.size(); ++k) {
      re[k] = response[k].real();
      im[k] = response[k].imag();
    }
    return frf(frequency_hz, re, im, coherence, false, options);
  });
}

Expected<Identification> identify_frf_magnitude_data(std::span<const double> frequency_hz,
                                                     std::span<const double> magnitude,
                                                     std::span<const double> coherence,
                                                     const FrfDataOptions& options) {
  return guarded(options.source, [&]() -> Expected<Identification> {
    return frf(frequency_hz, magnitude, {}, coherence, true, options);
  });
}

Expected<Identification> identify_sweep_data(std::span<const double> input,
                                             std::span<const double> output, double sample_rate_hz,
                                             const SweepDataOptions& options) {
  return guarded(options.source, [&]() -> Expected<Identification> {
    if (auto e = check_size(output.size(), input.size(), "output", "input", options.source))
      return std::unexpected(*e);
    auto rec = uniform_record(input.size(), sample_rate_hz, options.source);
    if (!rec) return std::unexpected(std::move(rec.error()));
    if (auto e = check_finite(input, "input", options.source)) return std::unexpected(*e);
    if (auto e = check_finite(output, "output", options.source)) return std::unexpected(*e);
    rec->channels.push_back(Channel{options.input_name, 1, to_vector(input), {}});
    rec->channels.push_back(Channel{options.output_name, 2, to_vector(output), {}});
    return sweep(std::move(rec), options);
  });
}

Expected<Identification> identify_sweep_data(std::span<const double> time_s,
                                             std::span<const double> input,
                                             std::span<const double> output,
                                             const SweepDataOptions& options) {
  return guarded(options.source, [&]() -> Expected<Identification> {
    if (auto e = check_size(input.size(), time_s.size(), "input", "time_s", options.source))
      return std::unexpected(*e);
    if (auto e = check_size(output.size(), time_s.size(), "output", "time_s", options.source))
      return std::unexpected(*e);
    if (auto e = check_finite(input, "input", options.source)) return std::unexpected(*e);
    if (auto e = check_finite(output, "output", options.source)) return std::unexpected(*e);
    return sweep(
        stamped_record(time_s, {{options.input_name, input}, {options.output_name, output}},
                       options.max_jitter_samples, options.source),
        options);
  });
}

}  // namespace sdofid
