// identify_batch and the outputs of a run of many records (see batch.hpp).
#include "sdofid/pipeline/batch.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>

#include "io/file_kind.hpp"
#include "io/loaders.hpp"
#include "output/format.hpp"
#include "sdofid/io/csv.hpp"
#include "sdofid/io/gaps.hpp"
#include "sdofid/io/frf.hpp"
#include "sdofid/output/report.hpp"
#include "sdofid/fit/sweep.hpp"
#include "sdofid/io/uff.hpp"

namespace sdofid {
namespace {

// A channel label of Identification::channel as a select_channel spec ("column 3" -> "3").
std::string channel_spec(std::string_view label) {
  constexpr std::string_view kColumn = "column ";
  if (label.starts_with(kColumn)) return std::string(label.substr(kColumn.size()));
  return std::string(label);
}

Expected<UffFunction> uff_block(const std::filesystem::path& path, const FileOptions& o) {
  auto blocks = read_uff58(path);
  if (!blocks) return std::unexpected(blocks.error());
  const std::size_t index = o.block ? *o.block - 1 : 0;
  if (index >= blocks->size()) return make_error(ErrorCode::kInvalidArgument, "no such block");
  return (*blocks)[index];
}

void fill_frf(PlotExtras& ex, const FrfRecord& frf) {
  ex.frf_frequency_hz = frf.frequency_hz;
  for (const auto& h : frf.response) {
    ex.frf_real.push_back(h.real());
    if (frf.has_phase) ex.frf_imag.push_back(h.imag());
  }
  ex.coherence = frf.coherence;
}

BatchItem run_one(const std::filesystem::path& path, const FileOptions& options,
                  const std::optional<PlotOptions>& plot, std::size_t index) {
  BatchItem item;
  item.path = path;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    FileOptions fo = options;
    if (plot) fo.identify.keep_curves = true;
    item.result = identify_file(path, fo);
    if (!item.result) {
      if (item.result.error().file.empty()) item.result.error().file = path.string();
    } else if (plot) {
      PlotOptions po = *plot;
      po.id_prefix += "-" + std::to_string(index + 1);
      item.svg = plot_svg(*item.result, load_plot_extras(path, options, *item.result), po);
      if (!options.identify.keep_curves) item.result->curves = Curves{};
    }
  } catch (const std::exception& e) {
    item.result = make_error(ErrorCode::kInternal, std::string("unexpected failure: ") + e.what(),
                             path.string());
  }
  item.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return item;
}

using detail::fmt;

std::string pad(std::string s, std::size_t w) {
  if (s.size() < w) s.append(w - s.size(), ' ');
  return s;
}

std::string pm(const char* f, double v, double s) {
  std::string out = fmt(f, v);
  if (std::isfinite(v) && !std::isnan(s)) out += " +- " + fmt("%.2g", s);  // inf: unbounded
  return out;
}

std::string csv_number(double v) {
  if (std::isnan(v)) return {};
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";  // an unbounded std
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string csv_field(std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

Error item_error(const BatchItem& item) {
  Error e = item.result.error();
  if (e.file.empty()) e.file = item.path.string();
  return e;
}

// ---- Temporary files removed on a signal ------------------------------------------------------

constexpr std::size_t kSlots = 16;
constexpr std::size_t kPathMax = 4096;
struct TempSlot {
  std::atomic<int> state{0};  // 0 free, 1 being set, 2 in use
  char path[kPathMax] = {};
};
// Constant-initialised: zero pages until used (a dynamic initialiser would touch all 16).
constinit TempSlot g_temp[kSlots];

int register_temp(const std::string& path) {
  if (path.size() >= kPathMax) return -1;
  for (std::size_t i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_temp[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(g_temp[i].path, path.c_str(), path.size() + 1);
      g_temp[i].state.store(2);
      return static_cast<int>(i);
    }
  }
  return -1;
}

void unregister_temp(int slot) {
  if (slot >= 0) g_temp[slot].state.store(0);
}

extern "C" void remove_temp_and_reraise(int sig) {
  for (auto& slot : g_temp)
    if (slot.state.load() == 2) ::unlink(slot.path);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

std::vector<BatchItem> identify_batch(std::span<const std::filesystem::path> paths,
                                      const FileOptions& options, unsigned threads,
                                      const BatchCallback& progress,
                                      const std::optional<PlotOptions>& plot) {
  const std::size_t n = paths.size();
  std::vector<BatchItem> items(n);
  if (n == 0) return items;
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, n));

  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::size_t done = 0, failed = 0;
  auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      BatchItem item = run_one(paths[i], options, plot, i);
      std::lock_guard lock(mutex);
      items[i] = std::move(item);
      ++done;
      if (!items[i].result) ++failed;
      if (progress) {
        try {
          progress(BatchProgress{done, n, i, failed, &items[i]});
        } catch (...) {
        }
      }
    }
  };
  if (threads == 1) {
    work();
  } else {
    std::vector<std::jthread> pool;
    pool.reserve(threads);
    for (unsigned t = 0; t < threads; ++t) pool.emplace_back(work);
  }
  return items;
}

namespace {
// load_time_record with its gaps repaired as identify_file repairs them (a sound, LabVIEW or
// MATLAB file as its loader reads it, io/loaders.hpp).
Expected<TimeRecord> load_gap_free(const std::filesystem::path& path, const FileOptions& o) {
  TimeRecordOptions to;
  to.sample_rate_hz = o.sample_rate_hz;
  Expected<TimeRecord> rec = make_error(ErrorCode::kInternal, "");
  if (auto loaded = detail::read_with_loader(path, {o.variable, o.sample_rate_hz})) {
    if (!*loaded) return std::unexpected(loaded->error());
    rec = std::move((*loaded)->record);
  } else {
    rec = load_time_record(path, to);
  }
  if (!rec) return rec;
  if (auto gaps = bridge_gaps(*rec); !gaps) return std::unexpected(gaps.error());
  return rec;
}
}  // namespace

PlotExtras load_plot_extras(const std::filesystem::path& path, const FileOptions& o,
                            const Identification& id) {
  PlotExtras ex;
  try {
    const bool uff = detail::is_uff_file(path);
    if (id.kind == "frf") {
      if (uff) {
        auto fn = uff_block(path, o);
        if (!fn) return ex;
        auto frf = to_frf_record(*fn, path.string());
        if (frf) fill_frf(ex, *frf);
      } else {
        auto frf = load_frf(path, o.column);
        if (frf) fill_frf(ex, *frf);
      }
    } else if (id.kind == "free_decay") {
      Expected<TimeRecord> rec = make_error(ErrorCode::kInternal, "");
      std::size_t ch = 0;
      if (uff) {
        auto fn = uff_block(path, o);
        if (!fn) return ex;
        rec = to_time_record(*fn, path.string());
      } else {
        rec = load_gap_free(path, o);
        if (!rec) return ex;
        auto c = select_channel(*rec, o.column.empty() ? channel_spec(id.channel) : o.column);
        if (!c) return ex;
        ch = *c;
      }
      if (!rec || ch >= rec->channels.size()) return ex;
      ex.record_time_s = std::move(rec->time_s);
      ex.record_values = std::move(rec->channels[ch].values);
    } else if (id.kind == "sweep" && !uff) {
      const auto arrow = id.channel.find(" -> ");
      if (arrow == std::string::npos) return ex;
      auto rec = load_gap_free(path, o);
      if (!rec) return ex;
      auto in = select_channel(*rec, channel_spec(id.channel.substr(0, arrow)));
      auto out = select_channel(*rec, channel_spec(id.channel.substr(arrow + 4)));
      if (!in || !out) return ex;
      // The same estimate as identify_sweep's frequency-domain route (default options).
      auto est =
          estimate_frf(rec->channels[*in].values, rec->channels[*out].values, rec->sample_rate_hz);
      if (est) fill_frf(ex, est->frf);
    }
  } catch (const std::exception&) {
    return PlotExtras{};
  }
  return ex;
}

Expected<std::vector<std::filesystem::path>> list_records(const std::filesystem::path& dir) {
  std::error_code ec;
  std::vector<std::filesystem::path> out;
  std::filesystem::directory_iterator it(dir, ec), end;
  if (ec)
    return make_error(ErrorCode::kIo, "cannot list the directory: " + ec.message(), dir.string());
  for (; it != end; it.increment(ec)) {
    if (ec)
      return make_error(ErrorCode::kIo, "cannot list the directory: " + ec.message(), dir.string());
    const std::string e = detail::lower_extension(it->path());
    if ((e == ".csv" || e == ".uff" || e == ".unv" || detail::is_loader_file(it->path())) &&
        it->is_regular_file(ec))
      out.push_back(it->path());
  }
  if (out.empty())
    return make_error(ErrorCode::kIo, "the directory holds no record (*.csv, *.uff, *.unv, *.wav, *.flac, *.lvm, *.mat, ...)",
                      dir.string());
  std::sort(out.begin(), out.end());
  return out;
}

int batch_exit_code(std::span<const BatchItem> items) {
  int worst = 0;
  for (const BatchItem& it : items) {
    if (!it.result)
      worst = std::max(worst, static_cast<int>(exit_code_for(it.result.error().code)));
    else if (it.result->status == Status::kSuspect)
      worst = std::max(worst, static_cast<int>(ExitCode::kSuspect));
  }
  return worst;
}

namespace {
constexpr std::size_t kKindWidth = 12, kNumberWidth = 26, kR2Width = 10;
}

std::string format_batch_header(std::size_t file_width) {
  return pad("file", file_width + 2) + pad("kind", kKindWidth) + pad("f_n [Hz]", kNumberWidth) +
         pad("zeta", kNumberWidth) + pad("R^2", kR2Width) + "status";
}

std::string format_batch_line(const BatchItem& item, std::size_t file_width) {
  std::string line = pad(item.path.string(), file_width + 2);
  if (!item.result) {
    const Error e = item_error(item);
    return line + pad("-", kKindWidth) + pad("-", kNumberWidth) + pad("-", kNumberWidth) +
           pad("-", kR2Width) + "error (exit " +
           std::to_string(static_cast<int>(exit_code_for(e.code))) + "): " + e.to_string();
  }
  const Identification& id = *item.result;
  const Estimate& r = id.recommended;
  line += pad(id.kind, kKindWidth) +
          pad(pm("%.6g", r.natural_frequency_hz, r.natural_frequency_hz_std), kNumberWidth) +
          pad(pm("%.5g", r.damping_ratio, r.damping_ratio_std), kNumberWidth) +
          pad(fmt("%.6f", id.fit.r_squared), kR2Width) + std::string(status_name(id.status));
  const std::size_t warnings = displayed_warnings(id).size();
  if (warnings > 0)
    line += " (" + std::to_string(warnings) + " warning" + (warnings > 1 ? "s" : "") + ")";
  return line;
}

std::string batch_json_line(const BatchItem& item) {
  if (item.result) return to_json(*item.result, -1);
  return error_to_json(item_error(item), -1);
}

std::string summary_csv(std::span<const BatchItem> items) {
  std::string out =
      "file,kind,natural_frequency_hz,natural_frequency_hz_std,damping_ratio,damping_ratio_std,"
      "method,r_squared,status,error\n";
  for (const BatchItem& it : items) {
    out += csv_field(it.path.string()) + ",";
    if (it.result) {
      const Identification& id = *it.result;
      const Estimate& r = id.recommended;
      out += csv_field(id.kind) + "," + csv_number(r.natural_frequency_hz) + "," +
             csv_number(r.natural_frequency_hz_std) + "," + csv_number(r.damping_ratio) + "," +
             csv_number(r.damping_ratio_std) + "," + csv_field(r.method) + "," +
             csv_number(id.fit.r_squared) + "," + std::string(status_name(id.status)) + ",\n";
    } else {
      out += ",,,,,,,error," + csv_field(item_error(it).to_string()) + "\n";
    }
  }
  return out;
}

std::string html_report(std::span<const BatchItem> items, std::string_view title) {
  std::size_t failed = 0;
  for (const BatchItem& it : items) failed += it.result ? 0 : 1;
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
       xml_escape(title) + "</title>\n";
  h += "<style>\n"
       "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;margin:24px;color:#222}\n"
       "table{border-collapse:collapse;font-size:13px}\n"
       "th,td{border:1px solid #ccc;padding:4px 8px;text-align:left}\n"
       "th{background:#f0f0f0}td.num{text-align:right;font-family:'DejaVu Sans Mono',monospace}\n"
       "tr.failed td{background:#fdecea}\n"
       "section{margin-top:32px;border-top:2px solid #ddd;padding-top:8px}\n"
       "pre{background:#f7f7f7;padding:8px;font-size:12px;overflow-x:auto}\n"
       ".error{color:#b00020;font-weight:bold}\n"
       "svg{max-width:100%;height:auto}\n"
       "</style>\n</head>\n<body>\n";
  h += "<h1>" + xml_escape(title) + "</h1>\n";
  h += "<p>" + std::to_string(items.size()) + " record(s), " +
       std::to_string(items.size() - failed) + " identified, " + std::to_string(failed) +
       " failed. f_n and &#950; are the recommended " +
       "estimates with their standard errors.</p>\n";
  h += "<table>\n<tr><th>#</th><th>file</th><th>kind</th><th>f_n [Hz]</th><th>&#177; std</th>"
       "<th>&#950;</th><th>&#177; std</th><th>method</th><th>R&#178;</th><th>status</th></tr>\n";
  for (std::size_t i = 0; i < items.size(); ++i) {
    const BatchItem& it = items[i];
    const std::string anchor = "record-" + std::to_string(i + 1);
    h += std::string("<tr") + (it.result ? "" : " class=\"failed\"") + "><td>" +
         std::to_string(i + 1) + "</td><td><a href=\"#" + anchor + "\">" +
         xml_escape(it.path.string()) + "</a></td>";
    if (it.result) {
      const Identification& id = *it.result;
      const Estimate& r = id.recommended;
      h += "<td>" + xml_escape(id.kind) + "</td><td class=\"num\">" +
           fmt("%.6g", r.natural_frequency_hz) + "</td><td class=\"num\">" +
           fmt("%.2g", r.natural_frequency_hz_std) + "</td><td class=\"num\">" +
           fmt("%.5g", r.damping_ratio) + "</td><td class=\"num\">" +
           fmt("%.2g", r.damping_ratio_std) + "</td><td>" + xml_escape(r.method) +
           "</td><td class=\"num\">" + fmt("%.6f", id.fit.r_squared) + "</td><td>" +
           std::string(status_name(id.status)) +
           (displayed_warnings(id).empty()
                ? std::string()
                : ", " + std::to_string(displayed_warnings(id).size()) + " warning(s)") +
           "</td></tr>\n";
    } else {
      const Error e = item_error(it);
      h += "<td colspan=\"7\" class=\"error\">error (exit " +
           std::to_string(static_cast<int>(exit_code_for(e.code))) +
           "): " + xml_escape(e.to_string()) + "</td><td>failed</td></tr>\n";
    }
  }
  h += "</table>\n";
  for (std::size_t i = 0; i < items.size(); ++i) {
    const BatchItem& it = items[i];
    h += "<section id=\"record-" + std::to_string(i + 1) + "\">\n<h2>" + std::to_string(i + 1) +
         ". " + xml_escape(it.path.string()) + "</h2>\n";
    if (!it.result) {
      h += "<p class=\"error\">" + xml_escape(item_error(it).to_string()) + "</p>\n</section>\n";
      continue;
    }
    h += "<pre>" + xml_escape(format_report(*it.result)) + "</pre>\n";
    std::string_view svg = it.svg;
    if (svg.starts_with("<?xml")) svg.remove_prefix(std::min(svg.size(), svg.find('\n') + 1));
    h += std::string(svg);
    h += "</section>\n";
  }
  h += "</body>\n</html>\n";
  return h;
}

Expected<void> write_file_atomic(const std::filesystem::path& path, std::string_view content) {
  auto fail = [&](const std::string& what, int err) {
    return make_error(ErrorCode::kIo,
                      "cannot write: " + what + (err ? ": " + std::string(std::strerror(err)) : ""),
                      path.string());
  };
  if (path.filename().empty()) return fail("not a file name", 0);
  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  std::string tmpl = (dir / ("." + path.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) return fail("cannot create a temporary file in " + dir.string(), errno);
  const int slot = register_temp(tmpl);
  auto abandon = [&](const std::string& what, int err) {
    ::close(fd);
    ::unlink(tmpl.c_str());
    unregister_temp(slot);
    return fail(what, err);
  };
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t w = ::write(fd, content.data() + written, content.size() - written);
    if (w < 0) {
      if (errno == EINTR) continue;
      return abandon("writing " + tmpl, errno);
    }
    written += static_cast<std::size_t>(w);
  }
  // The permissions a new file gets (0666 less the umask), or those of the file replaced.
  struct stat st {};
  mode_t mode = 0;
  if (::stat(path.c_str(), &st) == 0) {
    mode = st.st_mode & 07777;
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  if (::fchmod(fd, mode) != 0) return abandon("setting the permissions of " + tmpl, errno);
  if (::fsync(fd) != 0) return abandon("flushing " + tmpl, errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmpl.c_str());
    unregister_temp(slot);
    return fail("closing " + tmpl, err);
  }
  if (::rename(tmpl.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmpl.c_str());
    unregister_temp(slot);
    return fail("renaming " + tmpl, err);
  }
  unregister_temp(slot);
  return {};
}

void remove_partial_output_on_signal() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, remove_temp_and_reraise);
}

bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec;
  if (std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec)) {
    const bool eq = std::filesystem::equivalent(a, b, ec);
    if (!ec) return eq;
  }
  const auto ca = std::filesystem::weakly_canonical(a, ec);
  if (ec) return a.lexically_normal() == b.lexically_normal();
  const auto cb = std::filesystem::weakly_canonical(b, ec);
  if (ec) return a.lexically_normal() == b.lexically_normal();
  return ca == cb;
}

}  // namespace sdofid
