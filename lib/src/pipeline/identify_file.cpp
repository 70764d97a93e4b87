// identify_file: from a path to an identification, choosing the reader and the route.
#include <algorithm>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "io/file_kind.hpp"
#include "sdofid/io/csv.hpp"
#include "sdofid/io/frf.hpp"
#include "sdofid/pipeline/ambient.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/io/uff.hpp"

namespace sdofid {

namespace {

constexpr std::pair<Route, const char*> kRouteNames[] = {
    {Route::kFreeDecay, "free_decay"}, {Route::kFrf, "frf"},         {Route::kSweep, "sweep"},
    {Route::kImpact, "impact"},        {Route::kAmbient, "ambient"},
};

// Every channel stationary response (classify_stationarity): the ambient route. A record
// chosen for a sweep (input/output given) or the FRF route never is.
bool all_stationary(const TimeRecord& rec, std::span<const std::size_t> channels) {
  return std::all_of(channels.begin(), channels.end(), [&](std::size_t c) {
    return classify_stationarity(rec.channels[c].values).stationary;
  });
}

}  // namespace

const char* route_name(Route route) noexcept {
  for (const auto& [r, name] : kRouteNames) {
    if (r == route) return name;
  }
  return "unknown";
}

std::optional<Route> parse_route(std::string_view name) noexcept {
  for (const auto& [r, n] : kRouteNames) {
    if (name == n) return r;
  }
  return std::nullopt;
}

namespace {

Expected<Identification> from_uff(const std::filesystem::path& path, const FileOptions& o) {
  auto blocks = read_uff58(path);
  if (!blocks) return std::unexpected(blocks.error());
  const std::size_t nb = blocks->size();
  std::size_t index = 0;
  if (o.block) {
    if (*o.block < 1 || *o.block > nb) {
      return make_error(ErrorCode::kInvalidArgument,
                        "--block " + std::to_string(*o.block) + " does not exist: the file has " +
                            std::to_string(nb) + " dataset-58 block(s)",
                        path.string());
    }
    index = *o.block - 1;
  } else if (nb > 1) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the file has " + std::to_string(nb) + " dataset-58 blocks: choose one with --block 1.." +
                          std::to_string(nb),
                      path.string());
  }
  const UffFunction& fn = (*blocks)[index];
  if (fn.function_type == 1) {
    auto rec = to_time_record(fn, path.string());
    if (!rec) return std::unexpected(rec.error());
    const std::size_t only[] = {0};
    const bool ambient = o.kind ? *o.kind == Route::kAmbient : all_stationary(*rec, only);
    auto id = ambient ? identify_ambient(*rec, only, o.identify) : identify_free_decay(*rec, 0, o.identify);
    if (id) id->channel = "block " + std::to_string(index + 1);
    return id;
  }
  auto frf = to_frf_record(fn, path.string());
  if (!frf) return std::unexpected(frf.error());
  return identify_frf(*frf, o.identify);
}

// The ambient route, when forced (--kind ambient) or when the record's channels (the chosen
// column, or all) are stationary and no sweep or FRF is asked for; nullopt: another route.
std::optional<Expected<Identification>> route_stationary(const TimeRecord& rec, const FileOptions& o,
                                                         bool sweep_chosen) {
  const bool forced = o.kind && *o.kind == Route::kAmbient;
  if (o.kind && !forced) return std::nullopt;
  if (!forced && (sweep_chosen || o.frf)) return std::nullopt;
  std::vector<std::size_t> chosen;
  if (!o.column.empty()) {
    auto ch = select_channel(rec, o.column);
    if (!ch) return std::unexpected(ch.error());
    chosen.push_back(*ch);
  } else {
    for (std::size_t c = 0; c < rec.channels.size(); ++c) chosen.push_back(c);
  }
  if (!forced && !all_stationary(rec, chosen)) return std::nullopt;
  // Chosen from the record: only where the free-decay route finds no decay (a decay that ends
  // early in a long, noisy record also passes the stationarity test).
  if (!forced && chosen.size() == 1) {
    auto decay = identify_free_decay(rec, chosen.front(), o.identify);
    if (decay || decay.error().code != ErrorCode::kNotIdentifiable) return decay;
  }
  return identify_ambient(rec, chosen, o.identify);
}

}  // namespace

namespace {

// Input/output record: input defaults to the first channel, output to the next.
Expected<Identification> from_sweep(const TimeRecord& rec, const FileOptions& o,
                                    const std::filesystem::path& path) {
  const std::size_t channels = rec.channels.size();
  std::size_t in = 0, out = 1;
  if (!o.input.empty()) {
    auto c = select_channel(rec, o.input);
    if (!c) return std::unexpected(c.error());
    in = *c;
  }
  if (!o.output.empty()) {
    auto c = select_channel(rec, o.output);
    if (!c) return std::unexpected(c.error());
    out = *c;
  } else {
    out = in + 1 < channels ? in + 1 : 0;
  }
  if (in == out || in >= channels || out >= channels) {
    return make_error(ErrorCode::kInvalidArgument,
                      "a sweep needs two different columns for input and output", path.string());
  }
  return identify_sweep(rec, in, out, o.frf || o.kind == Route::kFrf, o.identify);
}

// A time record: ambient, free decay or sweep.
Expected<Identification> from_time_record(const TimeRecord& rec, const FileOptions& o,
                                          const std::filesystem::path& path) {
  const std::size_t channels = rec.channels.size();
  const bool sweep_chosen = !o.input.empty() || !o.output.empty() || o.kind == Route::kSweep;
  if (auto id = route_stationary(rec, o, sweep_chosen)) return std::move(*id);
  const bool decay_chosen = o.kind == Route::kFreeDecay || o.kind == Route::kImpact;
  if (decay_chosen || !o.column.empty() || channels == 1 ||
      (!sweep_chosen && !o.frf && channels > 2)) {
    auto ch = select_channel(rec, o.column);
    if (!ch) return std::unexpected(ch.error());
    return identify_free_decay(rec, *ch, o.identify);
  }
  return from_sweep(rec, o, path);
}

}  // namespace

Expected<Identification> identify_file(const std::filesystem::path& path, const FileOptions& o) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return make_error(ErrorCode::kIo, "no such file", path.string());
  }
  if (std::filesystem::is_directory(path, ec)) {
    return make_error(ErrorCode::kIo, "is a directory, not a record", path.string());
  }
  if (detail::is_uff_file(path)) return from_uff(path, o);

  auto table = read_csv(path);
  if (!table) return std::unexpected(table.error());
  if (looks_like_frf_table(*table)) {
    auto frf = to_frf_record(*table, o.column);
    if (!frf) return std::unexpected(frf.error());
    return identify_frf(*frf, o.identify);
  }

  TimeRecordOptions to;
  to.sample_rate_hz = o.sample_rate_hz;
  auto rec = to_time_record(std::move(*table), to);
  if (!rec) return std::unexpected(rec.error());
  return from_time_record(*rec, o, path);
}

}  // namespace sdofid
