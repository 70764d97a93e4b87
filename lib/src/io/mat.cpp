// select_mat_record: which variables of a MAT-file are the record (issue 23, item 2); the
// rest of read_mat (libmatio) is in mat_read.cpp. The record is built as a Table and turned
// into a time record by to_time_record, so the checks of a time axis are the CSV loader's.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <string_view>
#include <utility>

#include "io/file_kind.hpp"
#include "output/format.hpp"
#include "sdofid/io/csv.hpp"
#include "sdofid/io/mat.hpp"

namespace sdofid {
namespace {

// A matrix with more channels than this (its shorter side) is not a record's channels (an
// image, a table of results): a convention, well above the channel counts of a DAQ record.
constexpr std::size_t kMaxMatrixChannels = 64;
// A time vector and a stated rate must agree to 1 % (as a CSV time column and --fs do).
constexpr double kRateAgreement = 0.01;

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
  return out;
}

bool one_of(std::string_view name, std::initializer_list<std::string_view> names) {
  const std::string l = lower(name);
  return std::find(names.begin(), names.end(), l) != names.end();
}

// Names of a sample rate in Hz and of a sample interval in s (a convention: the spellings of
// MATLAB scripts and DAQ exports).
bool is_rate_name(std::string_view n) {
  return one_of(n, {"fs", "fs_hz", "sample_rate", "sample_rate_hz", "samplerate", "sampling_rate",
                    "samplingrate", "sampling_frequency", "sample_frequency", "srate", "sr",
                    "rate", "fsamp", "f_s"});
}
bool is_interval_name(std::string_view n) {
  return one_of(n, {"dt", "dt_s", "ts", "delta_t", "deltat", "sample_interval", "sampling_interval",
                    "sample_time", "delta_x", "t_s_sample", "tsamp"});
}
// Usual names of a measured signal, which decide the record's length when there is no time
// vector.
bool is_signal_name(std::string_view n) {
  return one_of(n, {"x", "y", "z", "u", "q", "a", "v", "d", "f", "acc", "accel", "acceleration",
                    "vel", "velocity", "disp", "displacement", "force", "data", "signal", "sig",
                    "response", "resp", "y_data", "ydata", "record", "measurement", "values"});
}

std::string_view leaf(std::string_view name) {
  const std::size_t dot = name.rfind('.');
  return dot == std::string_view::npos ? name : name.substr(dot + 1);
}
std::string_view group_of(std::string_view name) {
  const std::size_t dot = name.rfind('.');
  return dot == std::string_view::npos ? std::string_view{} : name.substr(0, dot);
}

std::string shape(const MatArray& a) {
  return std::to_string(a.rows) + "x" + std::to_string(a.cols);
}
std::string described(const MatArray& a) { return a.name + " (" + shape(a) + ")"; }

bool is_scalar(const MatArray& a) { return a.rows == 1 && a.cols == 1; }
bool is_vector(const MatArray& a) { return (a.rows == 1) != (a.cols == 1) && a.values.size() >= 2; }
std::size_t length(const MatArray& a) { return is_vector(a) ? a.values.size() : std::max(a.rows, a.cols); }

// What the arrays of one group are.
struct Group {
  std::string name{};  // "" for the top level
  const MatArray* time = nullptr;
  const MatArray* rate = nullptr;  // a rate in Hz or an interval in s
  bool rate_is_interval = false;
  std::vector<const MatArray*> signals{};
  std::vector<const MatArray*> scalars{};  // other scalars (left out)
};

void place(Group& g, const MatArray& a) {
  const std::string_view n = leaf(a.name);
  if (is_scalar(a) && (is_rate_name(n) || is_interval_name(n)) && !g.rate) {
    g.rate = &a;
    g.rate_is_interval = is_interval_name(n);
  } else if (is_scalar(a) || a.values.empty()) {
    g.scalars.push_back(&a);
  } else if (is_vector(a) && time_unit_to_seconds(n) && !g.time) {
    g.time = &a;
  } else {
    g.signals.push_back(&a);
  }
}

std::vector<Group> groups_of(const std::vector<MatArray>& arrays) {
  std::vector<Group> groups;
  for (const MatArray& a : arrays) {
    const std::string_view gname = group_of(a.name);
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) { return g.name == gname; });
    if (it == groups.end()) {
      groups.push_back(Group{std::string(gname)});
      it = groups.end() - 1;
    }
    place(*it, a);
  }
  return groups;
}

std::string list_arrays(const std::vector<MatArray>& arrays) {
  std::string s;
  for (const MatArray& a : arrays) s += (s.empty() ? "" : ", ") + described(a);
  return s.empty() ? "none" : s;
}

// The stated rate in Hz (a rate, or 1 / an interval); nullopt when not positive and finite.
std::optional<double> stated_rate(const Group& g) {
  if (!g.rate) return std::nullopt;
  const double v = g.rate->values.front();
  const double fs = g.rate_is_interval ? 1.0 / v : v;
  if (!(v > 0.0) || !std::isfinite(fs) || !std::isfinite(v)) return std::nullopt;
  return fs;
}

// A matrix's sample axis for records of n samples: true when its rows are the samples.
bool rows_are_samples(const MatArray& a, std::size_t n) {
  if (a.rows == n) return true;
  if (a.cols == n) return false;
  return a.rows >= a.cols;
}

double at(const MatArray& a, std::size_t r, std::size_t c) { return a.values[c * a.rows + r]; }

// The columns (as channels of n samples) of a signal array, named for it.
void add_channels(const MatArray& a, std::size_t n, Table& t) {
  if (is_vector(a)) {
    t.names.emplace_back(leaf(a.name));
    t.columns.push_back(a.values);
    return;
  }
  const bool by_rows = rows_are_samples(a, n);
  const std::size_t k = by_rows ? a.cols : a.rows;
  const std::string base(leaf(a.name));
  for (std::size_t j = 0; j < k; ++j) {
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = by_rows ? at(a, i, j) : at(a, j, i);
    t.names.push_back(base + (by_rows ? "(:," + std::to_string(j + 1) + ")"
                                      : "(" + std::to_string(j + 1) + ",:)"));
    t.columns.push_back(std::move(v));
  }
}

bool usable_signal(const MatArray& a) {
  return is_vector(a) || (std::min(a.rows, a.cols) <= kMaxMatrixChannels && std::max(a.rows, a.cols) >= 2);
}

// The record's length: the time vector's, else the first usually named signal's, else the
// first usable signal's.
std::size_t record_length(const Group& g) {
  if (g.time) return g.time->values.size();
  for (const MatArray* a : g.signals)
    if (usable_signal(*a) && is_signal_name(leaf(a->name))) return length(*a);
  for (const MatArray* a : g.signals)
    if (usable_signal(*a)) return length(*a);
  return 0;
}

// A matrix's first sample-axis column that strictly increases with a uniform step (to 1e-6
// of the step: a time column written by a script, not a measured signal).
bool first_column_is_time(const MatArray& a, std::size_t n) {
  if (is_vector(a)) return false;
  const bool by_rows = rows_are_samples(a, n);
  if ((by_rows ? a.cols : a.rows) < 2 || n < 3) return false;
  auto v = [&](std::size_t i) { return by_rows ? at(a, i, 0) : at(a, 0, i); };
  const double step = (v(n - 1) - v(0)) / static_cast<double>(n - 1);
  if (!(step > 0.0) || !std::isfinite(step)) return false;
  for (std::size_t i = 1; i < n; ++i) {
    if (!(v(i) > v(i - 1)) || std::abs(v(i) - v(0) - static_cast<double>(i) * step) > 1e-6 * step)
      return false;
  }
  return true;
}

// The group --variable names, and the signal it names (nullptr: the whole group).
struct Chosen {
  const Group* group = nullptr;
  const MatArray* signal = nullptr;
};

Expected<Chosen> choose_named(const std::vector<Group>& groups, const std::vector<MatArray>& arrays,
                              const std::string& name, const std::string& source) {
  for (const Group& g : groups) {
    if (!g.name.empty() && (g.name == name)) return Chosen{&g, nullptr};
  }
  for (const Group& g : groups) {
    for (const MatArray* a : g.signals)
      if (a->name == name) return Chosen{&g, a};
    for (const MatArray* a : {g.time, g.rate})
      if (a && a->name == name) {
        return make_error(ErrorCode::kInvalidArgument,
                          "--variable " + name + ": '" + name + "' is the record's " +
                              (a == g.time ? "time vector" : "sample rate") + ", not a signal",
                          source);
      }
    for (const MatArray* a : g.scalars)
      if (a->name == name) {
        return make_error(ErrorCode::kInvalidArgument,
                          "--variable " + name + ": '" + name + "' is " + shape(*a) +
                              ", not a signal (a vector or an N x k matrix)", source);
      }
  }
  return make_error(ErrorCode::kInvalidArgument,
                    "--variable " + name + ": no such numeric variable or struct in the file; it holds " +
                        list_arrays(arrays),
                    source);
}

Expected<Chosen> choose(const std::vector<Group>& groups, const std::vector<MatArray>& arrays,
                        const MatOptions& o, const std::string& source) {
  if (!o.variable.empty()) return choose_named(groups, arrays, o.variable, source);
  std::vector<const Group*> with;
  for (const Group& g : groups)
    if (record_length(g) > 0) with.push_back(&g);
  if (with.empty()) {
    const bool shaped = std::ranges::any_of(groups, [](const Group& g) { return !g.signals.empty(); });
    return make_error(ErrorCode::kMalformedInput,
                      (shaped ? "no array of a record's shape (a vector, or an N x k matrix of at most " +
                                    std::to_string(kMaxMatrixChannels) + " channels)"
                              : std::string("no numeric vector or matrix to read as a signal")) +
                          "; the file holds " + list_arrays(arrays),
                      source);
  }
  if (with.front()->name.empty() || with.size() == 1) return Chosen{with.front(), nullptr};
  std::string names;
  for (const Group* g : with) names += (names.empty() ? "" : ", ") + g->name;
  return make_error(ErrorCode::kInvalidArgument,
                    "several structs hold signals (" + names + "): choose one with --variable",
                    source);
}

// The signal arrays kept (length n) and those left out, with why.
std::vector<const MatArray*> kept_signals(const Group& g, const MatArray* only, std::size_t n,
                                          std::vector<std::string>& left_out) {
  std::vector<const MatArray*> kept;
  for (const MatArray* a : g.signals) {
    if (only && a != only) {
      left_out.push_back(a->name + " (not the --variable)");
    } else if (!usable_signal(*a)) {
      left_out.push_back(described(*a) + " (not a record's shape)");
    } else if (is_vector(*a) ? a->values.size() != n : (a->rows != n && a->cols != n)) {
      left_out.push_back(described(*a) + " (not " + std::to_string(n) + " samples)");
    } else {
      kept.push_back(a);
    }
  }
  for (const MatArray* a : g.scalars) left_out.push_back(described(*a) + " (a scalar)");
  return kept;
}

// An error of to_time_record (lines are rows of the table, 1-based) as the MAT-file's.
Error as_mat_error(Error e, const std::string& time_name) {
  if (e.line > 0 && !time_name.empty()) {
    e.message = "'" + time_name + "', element " + std::to_string(e.line) + ": " + e.message;
  }
  e.line = e.column = 0;
  return e;
}

// The time axis: the time vector (in seconds), a matrix's first column, or the rate.
struct TimeSource {
  std::string name;       // the time vector's name, "" for a rate
  double seconds = 1.0;   // unit factor of the time vector
  std::string from;       // for MatRecord::time_from
};

// A time vector and a stated rate that disagree (more than kRateAgreement).
std::optional<Error> rate_disagreement(const Group& g, const std::string& source) {
  const auto fs = stated_rate(g);
  if (!g.time || !fs) return std::nullopt;
  const auto& t = g.time->values;
  const double k = time_unit_to_seconds(leaf(g.time->name)).value_or(1.0);
  const double from_t = static_cast<double>(t.size() - 1) / ((t.back() - t.front()) * k);
  if (!std::isfinite(from_t) || std::abs(from_t / *fs - 1.0) <= kRateAgreement) return std::nullopt;
  return Error{ErrorCode::kMalformedInput,
               "the time vector '" + g.time->name + "' gives " + detail::significant(from_t, 6) +
                   " Hz, '" + g.rate->name + "' states " + detail::significant(*fs, 6) +
                   " Hz (they must agree within 1 %)",
               source, 0, 0};
}

// A chosen signal that has no side as long as the time vector.
std::optional<Error> length_mismatch(const Group& g, const MatArray* signal, const std::string& source) {
  if (!g.time || !signal) return std::nullopt;
  const std::size_t n = g.time->values.size();
  if (is_vector(*signal) ? signal->values.size() == n : (signal->rows == n || signal->cols == n))
    return std::nullopt;
  return Error{ErrorCode::kMalformedInput,
               "--variable " + signal->name + ": it is " + shape(*signal) + ", the time vector '" +
                   g.time->name + "' has " + std::to_string(n) + " samples",
               source, 0, 0};
}

// The time axis of the table: the time vector (its name returned, for errors), else the
// group's stated rate, else --fs.
std::string time_axis(const Group& g, const MatOptions& o, Table& t, TimeRecordOptions& to,
                      MatRecord& out) {
  out.rate_stated = true;
  if (g.time) {
    t.names.emplace_back(leaf(g.time->name));
    t.columns.push_back(g.time->values);
    out.time_from = "the time vector '" + g.time->name + "'";
    return g.time->name;
  }
  if (auto fs = stated_rate(g)) {
    to.sample_rate_hz = *fs;
    out.time_from = "'" + g.rate->name + "' (" + detail::significant(*fs, 6) + " Hz)";
  } else {
    to.sample_rate_hz = o.sample_rate_hz;
    out.time_from = "--fs";
    out.rate_stated = false;
  }
  return {};
}

}  // namespace

bool is_mat_file(const std::filesystem::path& p) { return detail::lower_extension(p) == ".mat"; }

std::string MatRecord::describe() const {
  std::string s = "read as MATLAB " + version + ": " + std::to_string(record.channels.size()) +
                  " channel(s) (";
  for (std::size_t c = 0; c < record.channels.size(); ++c)
    s += (c ? ", " : "") + record.channels[c].name;
  s += ") from ";
  for (std::size_t i = 0; i < signals.size(); ++i) s += (i ? ", " : "") + signals[i];
  s += "; time from " + time_from;
  if (!left_out.empty()) {
    s += "; left out: ";
    for (std::size_t i = 0; i < left_out.size(); ++i) s += (i ? ", " : "") + left_out[i];
  }
  return s;
}

Expected<MatRecord> select_mat_record(const std::vector<MatArray>& arrays,
                                      std::vector<std::string> left_out, const MatOptions& o,
                                      const std::string& source) {
  const std::vector<Group> groups = groups_of(arrays);
  auto chosen = choose(groups, arrays, o, source);
  if (!chosen) return std::unexpected(chosen.error());
  const Group& g = *chosen->group;
  for (const Group& other : groups)
    if (&other != &g) left_out.push_back((other.name.empty() ? "the top level" : other.name) + " (another group)");
  if (auto e = rate_disagreement(g, source)) return std::unexpected(*e);
  if (auto e = length_mismatch(g, chosen->signal, source)) return std::unexpected(*e);
  const std::size_t n = chosen->signal && !g.time ? length(*chosen->signal) : record_length(g);
  MatRecord out;
  Table t;
  t.source = source;
  t.has_header = true;
  t.first_row_line = 1;
  TimeRecordOptions to;
  std::string time_name;
  time_name = time_axis(g, o, t, to, out);
  const auto kept = kept_signals(g, chosen->signal, n, left_out);
  if (kept.empty()) {
    return make_error(ErrorCode::kMalformedInput,
                      "no signal of " + std::to_string(n) + " samples beside the time vector '" +
                          (g.time ? g.time->name : std::string()) + "'; the file holds " + list_arrays(arrays),
                      source);
  }
  for (const MatArray* a : kept) {
    add_channels(*a, n, t);
    out.signals.push_back(described(*a));
  }
  if (!out.rate_stated && first_column_is_time(*kept.front(), n)) {
    t.names[0] = "t";
    to.sample_rate_hz.reset();
    time_name = kept.front()->name + "(:,1)";
    out.time_from = "the first column of '" + kept.front()->name + "'";
    out.rate_stated = true;
  }
  if (!out.rate_stated && !o.sample_rate_hz) {
    return make_error(ErrorCode::kInvalidArgument,
                      "no time vector (t, time, time_s, ...) and no sample rate (fs, dt, ...) in " +
                          (g.name.empty() ? std::string("the file") : "struct '" + g.name + "'") +
                          " for " + out.signals.front() + "; give the sample rate (--fs)",
                      source);
  }
  t.first_row_line = 1;
  auto rec = to_time_record(std::move(t), to);
  if (!rec) return std::unexpected(as_mat_error(rec.error(), time_name));
  out.record = std::move(*rec);
  out.left_out = std::move(left_out);
  return out;
}

}  // namespace sdofid
