// identify_file: from a path to an identification, choosing the reader and the route.
#include <string>

#include "io/file_kind.hpp"
#include "output/format.hpp"
#include "sdofid/io/csv.hpp"
#include "sdofid/io/frf.hpp"
#include "sdofid/io/gaps.hpp"
#include "sdofid/io/sound.hpp"
#include "sdofid/pipeline/classify.hpp"
#include "sdofid/pipeline/hits.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/pipeline/identify_multi.hpp"
#include "sdofid/pipeline/qualify.hpp"
#include "sdofid/io/uff.hpp"

namespace sdofid {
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
    auto id = identify_decay_record(*rec, 0, o.identify);
    if (id) id->channel = "block " + std::to_string(index + 1);
    return id;
  }
  auto frf = to_frf_record(fn, path.string());
  if (!frf) return std::unexpected(frf.error());
  return identify_frf(*frf, o.identify);
}

// The route of a time record by its classification (with nothing chosen on the command line).
Expected<Identification> route_time_record(const TimeRecord& rec, const RecordPlan& plan,
                                           const IdentifyOptions& options) {
  switch (plan.kind) {
    case RecordClass::kFreeDecay:
      return identify_decay_record(rec, plan.responses.empty() ? 0 : plan.responses.front(), options);
    case RecordClass::kMultiResponse:
      return identify_responses(rec, plan, options);
    case RecordClass::kImpact:
      return identify_impact(rec, plan, options);
    case RecordClass::kSweep:
      break;
  }
  return identify_sweep(rec, plan.input.value_or(0), plan.responses.empty() ? 1 : plan.responses.front(),
                        false, options);
}

// The classified route (issue 21, item 1: what the record is, from its names and signals),
// with what each column was taken for where there was a choice, and the status rules.
Expected<Identification> identify_classified(const TimeRecord& rec, const FileOptions& o) {
  const RecordPlan plan = classify_record(rec);
  Expected<Identification> id = route_time_record(rec, plan, o.identify);
  if (id && rec.channels.size() > 1) id->columns = column_beliefs(plan);
  if (id) qualify(*id);  // pipeline/qualify.cpp; idempotent
  return id;
}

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

// A time record: the chosen channel's decay, the classified route, or the chosen sweep.
Expected<Identification> identify_time_record(const TimeRecord& rec, const FileOptions& o) {
  const bool sweep_chosen = !o.input.empty() || !o.output.empty();
  if (!o.column.empty() || (rec.channels.size() == 1 && (sweep_chosen || o.frf))) {
    auto ch = select_channel(rec, o.column);
    if (!ch) return std::unexpected(ch.error());
    return identify_decay_record(rec, *ch, o.identify);
  }
  if (!sweep_chosen && !o.frf) return identify_classified(rec, o);
  auto io = sweep_columns(rec, o);
  if (!io) return std::unexpected(io.error());
  return identify_sweep(rec, io->first, io->second, o.frf, o.identify);
}

// A delimited text table: an FRF table, or a time record (its gaps repaired first: the
// longest gap-free part, io/gaps.hpp; a result from fewer samples than measured is suspect).
Expected<Identification> from_table(const std::filesystem::path& path, const FileOptions& o) {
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
  auto gaps = bridge_gaps(*rec);
  if (!gaps) return std::unexpected(gaps.error());
  auto id = identify_time_record(*rec, o);
  if (id && gaps->any()) {
    id->warnings.push_back(gaps->describe());
    add_suspicion(*id, Suspicion::kMissingSamples);
  }
  return id;
}

// A sound file (io/sound.hpp): its header's rate; how its samples were scaled is reported.
Expected<Identification> from_sound(const std::filesystem::path& path, const FileOptions& o) {
  auto sound = read_sound(path);
  if (!sound) return std::unexpected(sound.error());
  auto id = identify_time_record(sound->record, o);
  if (!id) return id;
  id->warnings.push_back(sound->describe());
  if (o.sample_rate_hz) {
    id->warnings.push_back("--fs does not apply: the sound file's header states the sample rate (" +
                           detail::significant(sound->record.sample_rate_hz, 6) + " Hz)");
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
  if (is_sound_file(path)) return from_sound(path, o);

  return from_table(path, o);
}

}  // namespace sdofid
