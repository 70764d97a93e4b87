// identify_file: from a path to an identification, choosing the reader and the route.
#include <algorithm>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "io/file_kind.hpp"
#include "io/loaders.hpp"
#include "output/format.hpp"
#include "sdofid/io/csv.hpp"
#include "sdofid/io/frf.hpp"
#include "sdofid/io/gaps.hpp"
#include "sdofid/pipeline/ambient.hpp"
#include "sdofid/pipeline/classify.hpp"
#include "sdofid/pipeline/hits.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/pipeline/identify_multi.hpp"
#include "sdofid/pipeline/qualify.hpp"
#include "sdofid/io/uff.hpp"

namespace sdofid {

namespace {

constexpr std::pair<Route, const char*> kRouteNames[] = {
    {Route::kFreeDecay, "free_decay"}, {Route::kFrf, "frf"},         {Route::kSweep, "sweep"},
    {Route::kImpact, "impact"},        {Route::kAmbient, "ambient"},
};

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

// The sweep's two columns: input defaults to the first channel, output to the next.
Expected<std::pair<std::size_t, std::size_t>> sweep_columns(const TimeRecord& rec,
                                                            const FileOptions& o) {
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
                      "a sweep needs two different columns for input and output", rec.source);
  }
  return std::pair{in, out};
}

// The chosen sweep (--input, --output, --frf, --kind sweep or frf).
Expected<Identification> from_sweep(const TimeRecord& rec, const FileOptions& o) {
  auto io = sweep_columns(rec, o);
  if (!io) return std::unexpected(io.error());
  return identify_sweep(rec, io->first, io->second, o.frf || o.kind == Route::kFrf, o.identify);
}

// The route of a time record by its plan (classified, or set by the options).
Expected<Identification> route_time_record(const TimeRecord& rec, const RecordPlan& plan,
                                           const IdentifyOptions& options) {
  switch (plan.kind) {
    case RecordClass::kFreeDecay:
      return identify_decay_record(rec, plan.responses.empty() ? 0 : plan.responses.front(), options);
    case RecordClass::kMultiResponse:
      return identify_responses(rec, plan, options);
    case RecordClass::kImpact:
      return identify_impact(rec, plan, options);
    case RecordClass::kAmbient:
      return identify_ambient(rec, plan.responses, options);
    case RecordClass::kSweep:
      break;
  }
  return identify_sweep(rec, plan.input.value_or(0), plan.responses.empty() ? 1 : plan.responses.front(),
                        false, options);
}

// The plan of one chosen response channel (--column): ambient when it is stationary response,
// else a free decay.
RecordPlan single_channel_plan(const TimeRecord& rec, std::size_t channel) {
  RecordPlan plan;
  plan.responses = {channel};
  plan.kind = all_stationary(rec, plan.responses) ? RecordClass::kAmbient : RecordClass::kFreeDecay;
  return plan;
}

// The responses a forced route without an input analyses: every channel but an input that a
// name, a unit or its shape states (not the two-channel default's unnamed first column).
void responses_without_input(RecordPlan& plan) {
  const bool stated = plan.input && plan.channels[*plan.input].role_source != RoleSource::kDefault;
  if (!stated) plan.input.reset();
  plan.responses.clear();
  for (auto& c : plan.channels) {
    if (plan.input && c.index == *plan.input) continue;
    c.role = ChannelRole::kResponse;
    plan.responses.push_back(c.index);
  }
}

// The plan `--kind` (ambient, free_decay, impact) sets: the classification's channels, the
// route forced; --column keeps that response alone, --input names the impact's force.
Expected<RecordPlan> forced_plan(const TimeRecord& rec, const FileOptions& o) {
  RecordPlan plan = classify_record(rec);
  if (*o.kind == Route::kImpact) {
    if (!o.input.empty()) {
      auto c = select_channel(rec, o.input);
      if (!c) return std::unexpected(c.error());
      plan.input = *c;
      plan.channels[*c].role = ChannelRole::kForce;
    }
    if (!plan.input) {
      return make_error(ErrorCode::kInvalidArgument,
                        "--kind impact needs a force channel: no column is named or shaped as one "
                        "(choose it with --input)", rec.source);
    }
  }
  responses_without_input(plan);
  if (!o.column.empty()) {
    auto c = select_channel(rec, o.column);
    if (!c) return std::unexpected(c.error());
    plan.responses = {*c};
  }
  switch (*o.kind) {
    case Route::kAmbient: plan.kind = RecordClass::kAmbient; break;
    case Route::kImpact: plan.kind = RecordClass::kImpact; break;
    default:
      plan.kind = plan.responses.size() == 1 ? RecordClass::kFreeDecay : RecordClass::kMultiResponse;
  }
  return plan;
}

// A route forced by --kind; the result says so (kind_source).
Expected<Identification> forced_route(const TimeRecord& rec, const FileOptions& o) {
  Expected<Identification> id;
  if (*o.kind == Route::kSweep || *o.kind == Route::kFrf) {
    id = from_sweep(rec, o);
  } else {
    auto plan = forced_plan(rec, o);
    if (!plan) return std::unexpected(plan.error());
    id = route_time_record(rec, *plan, o.identify);
    if (id && rec.channels.size() > 1 && o.column.empty()) id->columns = column_beliefs(*plan);
  }
  if (!id) return id;
  id->kind_source = KindSource::kOption;
  qualify(*id);  // pipeline/qualify.cpp; idempotent
  return id;
}

// A time record: the route --kind forces, else the chosen channel's (ambient when it is
// stationary response, else its decays), the chosen sweep, or the classified route (issue 21,
// item 1: what the record is, from its names and signals) with what each column was taken for
// where there was a choice; then the status rules.
Expected<Identification> from_time_record(const TimeRecord& rec, const FileOptions& o) {
  if (o.kind) return forced_route(rec, o);
  const std::size_t channels = rec.channels.size();
  const bool sweep_chosen = !o.input.empty() || !o.output.empty();
  if (!o.column.empty() || (channels == 1 && (sweep_chosen || o.frf))) {
    auto ch = select_channel(rec, o.column);
    if (!ch) return std::unexpected(ch.error());
    return route_time_record(rec, single_channel_plan(rec, *ch), o.identify);
  }
  if (sweep_chosen || o.frf) return from_sweep(rec, o);
  const RecordPlan plan = classify_record(rec);
  Expected<Identification> id = route_time_record(rec, plan, o.identify);
  if (id && channels > 1) id->columns = column_beliefs(plan);
  if (id) qualify(*id);  // pipeline/qualify.cpp; idempotent
  return id;
}

// "2:+Z": a UFF DOF as node and direction (X, Y, Z translations, RX, RY, RZ rotations).
std::string dof_name(int node, int direction) {
  static constexpr const char* kAxes[] = {"X", "Y", "Z", "RX", "RY", "RZ"};
  std::string out = std::to_string(node);
  const int a = direction < 0 ? -direction : direction;
  if (a >= 1 && a <= 6) out += std::string(":") + (direction < 0 ? "-" : "+") + kAxes[a - 1];
  else if (direction != 0) out += ":" + std::to_string(direction);
  return out;
}

bool all_frequency_blocks(const std::vector<UffFunction>& blocks) {
  return std::none_of(blocks.begin(), blocks.end(), [](const UffFunction& f) {
    return f.function_type == kUffTimeResponse;
  });
}

// Every block of a universal file of FRFs (no --block): each named by its response DOF (and its
// reference DOF where two blocks share a response), then identify_frfs.
Expected<Identification> from_uff_frfs(const std::vector<UffFunction>& blocks,
                                       const std::filesystem::path& path, const FileOptions& o) {
  std::vector<FrfRecord> frfs;
  std::vector<std::string> names;
  for (const UffFunction& fn : blocks) {
    auto frf = to_frf_record(fn, path.string());
    if (!frf) return std::unexpected(frf.error());
    names.push_back(dof_name(fn.response_node, fn.response_direction));
    frfs.push_back(std::move(*frf));
  }
  for (std::size_t k = 0; k < frfs.size(); ++k) {
    const bool shared = std::count(names.begin(), names.end(), names[k]) > 1;
    frfs[k].name = shared ? names[k] + "/" + dof_name(blocks[k].reference_node, blocks[k].reference_direction)
                          : names[k];
  }
  return identify_frfs(frfs, o.identify);
}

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
  } else if (nb > 1 && all_frequency_blocks(*blocks)) {
    return from_uff_frfs(*blocks, path, o);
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
    auto id = from_time_record(*rec, o);
    if (id) id->channel = "block " + std::to_string(index + 1);
    return id;
  }
  auto frf = to_frf_record(fn, path.string());
  if (!frf) return std::unexpected(frf.error());
  return identify_frf(*frf, o.identify);
}


// A time record that may have gaps (NaN samples): repaired first (the longest gap-free part,
// io/gaps.hpp; a result from fewer samples than measured is suspect), then identified.
Expected<Identification> from_gappy_record(TimeRecord& rec, const FileOptions& o) {
  auto gaps = bridge_gaps(rec);
  if (!gaps) return std::unexpected(gaps.error());
  auto id = from_time_record(rec, o);
  if (id && gaps->any()) {
    id->warnings.push_back(gaps->describe());
    add_suspicion(*id, Suspicion::kMissingSamples);
  }
  return id;
}

// A delimited text table: an FRF table, or a time record (its gaps repaired first: the
// longest gap-free part, io/gaps.hpp; a result from fewer samples than measured is suspect).
Expected<Identification> from_table(const std::filesystem::path& path, const FileOptions& o) {
  auto table = read_csv(path);
  if (!table) return std::unexpected(table.error());
  if (looks_like_frf_table(*table)) {
    if (o.column.empty()) {
      auto columns = list_frf_columns(*table);
      if (columns && columns->size() > 1) {
        auto frfs = to_frf_records(*table);
        if (!frfs) return std::unexpected(frfs.error());
        return identify_frfs(*frfs, o.identify);
      }
    }
    auto frf = to_frf_record(*table, o.column);
    if (!frf) return std::unexpected(frf.error());
    return identify_frf(*frf, o.identify);
  }
  TimeRecordOptions to;
  to.sample_rate_hz = o.sample_rate_hz;
  auto rec = to_time_record(std::move(*table), to);
  if (!rec) return std::unexpected(rec.error());
  return from_gappy_record(*rec, o);
}

// A file a format loader reads (io/loaders.hpp: sound, LabVIEW, MATLAB): what the loader read
// is reported, and a --fs the file's own rate overrides is said not to apply.
Expected<Identification> from_loaded(detail::LoadedRecord& loaded, const FileOptions& o) {
  auto id = from_gappy_record(loaded.record, o);
  if (!id) return id;
  id->warnings.push_back(loaded.description);
  if (o.sample_rate_hz && !loaded.rate_stated_by.empty()) {
    id->warnings.push_back("--fs does not apply: " + loaded.rate_stated_by + " states the sample rate (" +
                           detail::significant(loaded.record.sample_rate_hz, 6) + " Hz)");
  }
  return id;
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
  if (auto loaded = detail::read_with_loader(path, {o.variable, o.sample_rate_hz})) {
    if (!*loaded) return std::unexpected(loaded->error());
    return from_loaded(**loaded, o);
  }

  return from_table(path, o);
}

}  // namespace sdofid
