// Speed and memory benchmark: `sdof-id FILE --json` end to end on free-decay CSV files of 10^4 to
// 2*10^7 samples, side by side with pandas.read_csv of the same file, plus the library's stages
// timed in-process (read_csv, to_time_record, identify_free_decay: the path identify_file takes).
//
//   bench_speed --sdof-id PATH [--python /usr/bin/python3] [--tmpdir DIR] [--quick] [--large]
//               [--sizes N1,N2,...] [--repeats R] [--markdown FILE] [--svg-dir DIR] [--check]
//               [--keep-files]
//
// Files: "time_s,accel_ms2" then "%.6f,%.7f" rows (about 22 bytes a row), written once per size
// and case into a temporary directory from simulate_free_decay (fs = 10 kHz, f_n = 50 Hz,
// SNR 40 dB), and removed at the end. Cases:
//   common  zeta = 0.02: the decay ends in the noise after about 0.7 s, the rest is noise;
//   hard    zeta such that the envelope falls to 30 % at the end: it rings through the record.
// Wall time and peak RSS of each child from posix_spawn + wait4 (ru_maxrss); the page cache is
// warm (the files were just written). Best of R runs (R = --repeats for N <= 2*10^6, else 1;
// sdof-id alone 3 R up to 10^5 samples, and for its start-up time).
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bench_util.hpp"
#include "sdofid/io/csv.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/model/simulate.hpp"

extern char** environ;

namespace {

using namespace sdofid_bench;
namespace fs = std::filesystem;

constexpr double kFs = 10000.0, kFn = 50.0, kNoise = 0.01;  // SNR 40 dB

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Case {
  std::string name;
  std::size_t samples = 0;
  double zeta = 0.0;
  fs::path file;
  std::uintmax_t bytes = 0;
};

double hard_zeta(std::size_t samples) {
  const double duration = static_cast<double>(samples) / kFs;
  return std::log(1.0 / 0.3) / (sdofid::kTwoPi * kFn * duration);
}

// Writes the record as CSV with std::to_chars (fixed, 6 and 7 decimals).
bool write_decay_csv(const Case& c) {
  sdofid::DecaySimulation s;
  s.natural_frequency_hz = kFn;
  s.damping_ratio = c.zeta;
  s.sample_rate_hz = kFs;
  s.samples = c.samples;
  s.quantity = sdofid::Quantity::kAcceleration;
  s.noise_std = kNoise;
  s.seed = 7 + c.samples;
  const sdofid::TimeRecord rec = sdofid::simulate_free_decay(s);
  if (rec.size() != c.samples) return false;
  std::FILE* f = std::fopen(c.file.c_str(), "wb");
  if (!f) return false;
  std::string buf;
  buf.reserve(1 << 22);
  buf += "time_s,accel_ms2\n";
  const auto& y = rec.channels.back().values;
  char line[64];
  for (std::size_t k = 0; k < c.samples; ++k) {
    char* p =
        std::to_chars(line, line + 32, static_cast<double>(k) / kFs, std::chars_format::fixed, 6)
            .ptr;
    *p++ = ',';
    p = std::to_chars(p, line + 64, y[k], std::chars_format::fixed, 7).ptr;
    *p++ = '\n';
    buf.append(line, static_cast<std::size_t>(p - line));
    if (buf.size() > (1u << 22) - 64) {
      std::fwrite(buf.data(), 1, buf.size(), f);
      buf.clear();
    }
  }
  std::fwrite(buf.data(), 1, buf.size(), f);
  return std::fclose(f) == 0;
}

struct ChildRun {
  bool ok = false;
  int exit_code = -1;
  double wall_s = kNaN, user_s = kNaN, sys_s = kNaN;
  double max_rss_mb = kNaN;
  long minor_faults = -1;  // ru_minflt; in best_of: the fewest, and the most in max_faults
  long max_faults = -1;
  double median_wall_s = kNaN;  // best_of only: the typical run, where wall_s is the best
  std::string output;  // stdout
};

// Runs argv with stdout to a file; wall time, CPU time and peak RSS from wait4.
ChildRun run_child(const std::vector<std::string>& args, const fs::path& stdout_file) {
  ChildRun r;
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, stdout_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return r;
  int status = 0;
  struct rusage ru {};
  if (wait4(pid, &status, 0, &ru) != pid) return r;
  r.wall_s = seconds_since(t0);
  r.user_s =
      static_cast<double>(ru.ru_utime.tv_sec) + 1e-6 * static_cast<double>(ru.ru_utime.tv_usec);
  r.sys_s =
      static_cast<double>(ru.ru_stime.tv_sec) + 1e-6 * static_cast<double>(ru.ru_stime.tv_usec);
  r.max_rss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // KiB -> MiB
  r.minor_faults = ru.ru_minflt;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.ok = r.exit_code == 0;
  std::ifstream in(stdout_file, std::ios::binary);
  r.output.assign(std::istreambuf_iterator<char>(in), {});
  return r;
}

// CPU time of this process (every thread: the decay fit uses a helper thread).
double process_cpu_s() {
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

struct Stages {
  bool ok = false;
  std::string error;
  double parse_s = kNaN, parse_cpu_s = kNaN, prep_s = kNaN, fit_s = kNaN, fit_cpu_s = kNaN;
  double fresh_parse_s = kNaN, fresh_parse_cpu_s = kNaN;  // read_csv in a fresh process
  double fn = kNaN, zeta = kNaN;
};

// The library's stages in-process, as identify_file runs them for a one-channel CSV decay.
Stages run_stages(const fs::path& file) {
  Stages s;
  auto t0 = std::chrono::steady_clock::now();
  const double c0 = process_cpu_s();
  auto table = sdofid::read_csv(file);
  s.parse_s = seconds_since(t0);
  s.parse_cpu_s = process_cpu_s() - c0;
  if (!table) {
    s.error = table.error().to_string();
    return s;
  }
  t0 = std::chrono::steady_clock::now();
  auto rec = sdofid::to_time_record(std::move(*table));
  s.prep_s = seconds_since(t0);
  if (!rec) {
    s.error = rec.error().to_string();
    return s;
  }
  t0 = std::chrono::steady_clock::now();
  const double c1 = process_cpu_s();
  auto id = sdofid::identify_free_decay(*rec, 0);
  s.fit_s = seconds_since(t0);
  s.fit_cpu_s = process_cpu_s() - c1;
  if (!id) {
    s.error = id.error().to_string();
    return s;
  }
  s.ok = true;
  s.fn = id->recommended.natural_frequency_hz;
  s.zeta = id->recommended.damping_ratio;
  return s;
}

constexpr std::size_t kParseRepeats = 7;

struct Row {
  Case c;
  ChildRun sdof, pandas;  // best of the repeats: wall, CPU and RSS each the minimum
  Stages stages;          // best of the repeats, per stage
  double cli_fn = kNaN, cli_zeta = kNaN;
  std::string problem;
};

double min_finite(const std::vector<double>& v) {
  double m = kNaN;
  for (double x : v)
    if (std::isfinite(x)) m = std::isfinite(m) ? std::min(m, x) : x;
  return m;
}

// sdof-id's runs of a file of n samples (or of a run that reads no file: n = 0): three times
// the repeats up to 10^5 samples, where a run takes milliseconds.
int small_reps(std::size_t n, int repeats) {
  return n <= 100000 ? 3 * repeats : repeats;
}

// The minimum of each measured quantity over the repeats.
ChildRun best_of(const std::vector<ChildRun>& runs) {
  ChildRun b;
  std::vector<double> w, c, r;
  for (const auto& x : runs) {
    w.push_back(x.wall_s);
    c.push_back(x.user_s + x.sys_s);
    r.push_back(x.max_rss_mb);
  }
  b.wall_s = min_finite(w);
  b.user_s = min_finite(c);  // user + sys
  b.sys_s = 0.0;
  b.max_rss_mb = min_finite(r);
  b.ok = !runs.empty();
  for (const auto& x : runs) b.ok = b.ok && x.ok;
  for (const auto& x : runs) {
    if (x.minor_faults < 0) continue;
    b.minor_faults = b.minor_faults < 0 ? x.minor_faults : std::min(b.minor_faults, x.minor_faults);
    b.max_faults = std::max(b.max_faults, x.minor_faults);
  }
  std::vector<double> finite;
  for (double x : w)
    if (std::isfinite(x)) finite.push_back(x);
  if (!finite.empty()) {
    std::sort(finite.begin(), finite.end());
    const std::size_t m = finite.size() / 2;
    b.median_wall_s = finite.size() % 2 ? finite[m] : 0.5 * (finite[m - 1] + finite[m]);
  }
  return b;
}

std::string human_n(std::size_t n) {
  if (n >= 1000000 && n % 1000000 == 0) return fmt("%zu M", n / 1000000);
  if (n >= 1000 && n % 1000 == 0) return fmt("%zu k", n / 1000);
  return fmt("%zu", n);
}

std::string loadavg() {
  std::ifstream f("/proc/loadavg");
  double a = kNaN, b = kNaN, c = kNaN;
  f >> a >> b >> c;
  return fmt("%.2f %.2f %.2f", a, b, c);
}

struct Args {
  std::string sdof_id, python = "/usr/bin/python3", markdown, svg_dir;
  fs::path tmpdir;
  bool quick = false, large = false, check = false, keep_files = false;
  std::vector<std::size_t> sizes;
  int repeats = 3;
};

int usage() {
  std::fprintf(stderr,
               "usage: bench_speed --sdof-id PATH [--python PY] [--tmpdir DIR] [--quick] [--large] "
               "[--sizes N1,N2,..] [--repeats R] [--markdown FILE] [--svg-dir DIR] [--check] "
               "[--keep-files]\n");
  return 2;
}

}  // namespace

// `bench_speed --parse-once FILE`: read_csv once in this fresh process; prints wall and CPU s.
int parse_once(const char* file) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = process_cpu_s();
  const auto table = sdofid::read_csv(file);
  const double wall = seconds_since(t0), cpu = process_cpu_s() - c0;
  if (!table) {
    std::fprintf(stderr, "%s\n", table.error().to_string().c_str());
    return 1;
  }
  std::printf("%.9f %.9f\n", wall, cpu);
  return 0;
}

int main(int argc, char** argv) {
  if (argc == 3 && std::string_view(argv[1]) == "--parse-once") return parse_once(argv[2]);
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string_view k = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (k == "--quick") {
      a.quick = true;
    } else if (k == "--large") {
      a.large = true;
    } else if (k == "--check") {
      a.check = true;
    } else if (k == "--keep-files") {
      a.keep_files = true;
    } else if (k == "--sdof-id" || k == "--python" || k == "--tmpdir" || k == "--markdown" ||
               k == "--svg-dir" || k == "--sizes" || k == "--repeats") {
      const char* v = value();
      if (!v) return usage();
      if (k == "--sdof-id") a.sdof_id = v;
      if (k == "--python") a.python = v;
      if (k == "--tmpdir") a.tmpdir = v;
      if (k == "--markdown") a.markdown = v;
      if (k == "--svg-dir") a.svg_dir = v;
      if (k == "--repeats") a.repeats = std::max(1, std::atoi(v));
      if (k == "--sizes") {
        std::string s = v;
        for (std::size_t pos = 0; pos < s.size();) {
          const std::size_t c = std::min(s.find(',', pos), s.size());
          a.sizes.push_back(
              static_cast<std::size_t>(std::strtod(s.substr(pos, c - pos).c_str(), nullptr)));
          pos = c + 1;
        }
      }
    } else {
      return usage();
    }
  }
  if (a.sdof_id.empty()) return usage();
  a.sdof_id = fs::absolute(a.sdof_id).string();
  if (a.sizes.empty()) {
    a.sizes = a.quick ? std::vector<std::size_t>{10000, 100000}
                      : std::vector<std::size_t>{10000, 100000, 1000000, 2000000, 10000000};
    if (a.large) a.sizes.push_back(20000000);
  }
  if (a.quick) a.repeats = 1;
  if (a.tmpdir.empty()) a.tmpdir = fs::temp_directory_path();
  const fs::path dir = a.tmpdir / fmt("sdofid_speed_%d", static_cast<int>(getpid()));
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "cannot create %s: %s\n", dir.c_str(), ec.message().c_str());
    return 1;
  }
  const std::string load_start = loadavg();
  std::error_code self_ec;
  const std::string self = fs::read_symlink("/proc/self/exe", self_ec).string();
  if (self_ec) {
    std::fprintf(stderr, "cannot find this program's path: %s\n", self_ec.message().c_str());
    return 1;
  }

  // Is pandas there? (and what its import alone costs)
  const bool have_pandas = access(a.python.c_str(), X_OK) == 0 &&
                           run_child({a.python, "-c", "import pandas"}, dir / "probe.out").ok;
  std::vector<ChildRun> imports;
  if (have_pandas) {
    for (int r = 0; r < std::max(3, a.repeats); ++r)
      imports.push_back(run_child({a.python, "-c", "import sys, pandas"}, dir / "probe.out"));
  } else {
    std::fprintf(stderr,
                 "warning: %s cannot import pandas: no side-by-side comparison (apt-get install "
                 "python3-pandas)\n",
                 a.python.c_str());
  }
  const ChildRun import_best = best_of(imports);
  const ChildRun version = run_child({a.sdof_id, "--version"}, dir / "version.out");

  std::vector<Row> rows;
  bool problems = false;
  const auto wall0 = std::chrono::steady_clock::now();
  for (std::size_t n : a.sizes) {
    for (const char* name : {"common", "hard"}) {
      Row row;
      row.c.name = name;
      row.c.samples = n;
      row.c.zeta = std::string_view(name) == "common" ? 0.02 : hard_zeta(n);
      row.c.file = dir / fmt("decay_%zu_%s.csv", n, name);
      std::fprintf(stderr, "N = %zu (%s, zeta = %.3g): writing %s\n", n, name, row.c.zeta,
                   row.c.file.c_str());
      if (!write_decay_csv(row.c)) {
        std::fprintf(stderr, "cannot write %s\n", row.c.file.c_str());
        return 1;
      }
      row.c.bytes = fs::file_size(row.c.file);
      const int reps = n <= 2000000 ? a.repeats : 1;
      std::vector<ChildRun> sdof_runs, pandas_runs;
      std::vector<double> parse, parse_cpu, prep, fit, fit_cpu;
      // Parse throughput is an absolute number (not a ratio to pandas measured alongside), and
      // this machine's speed drifts by tens of percent over tens of seconds: read_csv alone, as
      // sdof-id runs it, in a fresh process (this one's heap has seen every earlier run), 7
      // times spread between the other runs, best of them.
      std::vector<double> fresh, fresh_cpu;
      const auto parse_in_child = [&] {
        const ChildRun c =
            run_child({self, "--parse-once", row.c.file.string()}, dir / "parse.out");
        double w = kNaN, u = kNaN;
        if (!c.ok || std::sscanf(c.output.c_str(), "%lf %lf", &w, &u) != 2) {
          row.problem += "read_csv in a child failed; ";
          return;
        }
        fresh.push_back(w);
        fresh_cpu.push_back(u);
      };
      const auto stages_in_process = [&] {
        const Stages st = run_stages(row.c.file);
        if (!st.ok) row.problem += "in-process: " + st.error + "; ";
        parse.push_back(st.parse_s);
        parse_cpu.push_back(st.parse_cpu_s);
        prep.push_back(st.prep_s);
        fit.push_back(st.fit_s);
        fit_cpu.push_back(st.fit_cpu_s);
        row.stages.ok = st.ok;
        row.stages.fn = st.fn;
        row.stages.zeta = st.zeta;
      };
      for (int r = 0; r < reps; ++r) {
        parse_in_child();
        if (have_pandas) {
          ChildRun p =
              run_child({a.python, "-c", "import sys, pandas; pandas.read_csv(sys.argv[1])",
                         row.c.file.string()},
                        dir / "pandas.out");
          if (!p.ok) row.problem += fmt("pandas exit %d; ", p.exit_code);
          pandas_runs.push_back(std::move(p));
        }
        ChildRun c = run_child({a.sdof_id, row.c.file.string(), "--json"}, dir / "sdof.out");
        if (!c.ok) {
          row.problem += fmt("sdof-id exit %d; ", c.exit_code);
        } else if (r == 0) {
          try {
            const auto j = nlohmann::json::parse(c.output);
            row.cli_fn = j.at("natural_frequency_hz").get<double>();
            row.cli_zeta = j.at("damping_ratio").get<double>();
          } catch (const std::exception& e) {
            row.problem += std::string("unreadable JSON: ") + e.what() + "; ";
          }
        }
        sdof_runs.push_back(std::move(c));
        stages_in_process();
      }
      // Up to 10^5 samples a run takes tens of milliseconds, where a moment's wait for a core
      // weighs most: sdof-id best of three times as many runs there (pandas' runs stay as they
      // are: the ratio to it is not a target at these sizes).
      for (int r = reps; r < small_reps(n, a.repeats); ++r) {
        ChildRun c = run_child({a.sdof_id, row.c.file.string(), "--json"}, dir / "sdof.out");
        if (!c.ok) row.problem += fmt("sdof-id exit %d; ", c.exit_code);
        sdof_runs.push_back(std::move(c));
      }
      // The in-process stages take seconds, not the minute of a pandas run: best of all the
      // repeats at every size (a single run on this shared machine can be 30 % slow).
      for (int r = reps; r < a.repeats; ++r) {
        parse_in_child();
        stages_in_process();
      }
      while (fresh.size() < kParseRepeats && row.problem.empty()) parse_in_child();
      row.stages.fresh_parse_s = min_finite(fresh);
      row.stages.fresh_parse_cpu_s = min_finite(fresh_cpu);
      row.sdof = best_of(sdof_runs);
      row.pandas = best_of(pandas_runs);
      row.stages.parse_s = min_finite(parse);
      row.stages.parse_cpu_s = min_finite(parse_cpu);
      row.stages.prep_s = min_finite(prep);
      row.stages.fit_s = min_finite(fit);
      row.stages.fit_cpu_s = min_finite(fit_cpu);
      const double fn_err = std::abs(row.cli_fn / kFn - 1.0),
                   z_err = std::abs(row.cli_zeta / row.c.zeta - 1.0);
      if (row.problem.empty() && !(fn_err < 1e-3 && z_err < 0.2))
        row.problem += fmt("wrong answer: f_n %.6g, zeta %.4g; ", row.cli_fn, row.cli_zeta);
      if (!row.problem.empty()) problems = true;
      std::fprintf(stderr,
                   "  %.1f MB: sdof-id %.3f s (CPU %.3f s, %.0f MB RSS), pandas %.3f s (CPU %.3f "
                   "s); parse %.3f s "
                   "(fresh process %.0f MB/s), prep %.3f s, identify %.3f s%s%s\n",
                   static_cast<double>(row.c.bytes) / 1e6, row.sdof.wall_s, row.sdof.user_s,
                   row.sdof.max_rss_mb, row.pandas.wall_s, row.pandas.user_s, row.stages.parse_s,
                   static_cast<double>(row.c.bytes) / 1e6 / row.stages.fresh_parse_s,
                   row.stages.prep_s, row.stages.fit_s,
                   row.problem.empty() ? "" : "  PROBLEM: ", row.problem.c_str());
      if (!a.keep_files) fs::remove(row.c.file, ec);
      rows.push_back(std::move(row));
    }
  }
  // Many short records in one process: what a record costs once the process is up and the FFT
  // plans are made (sdof-id runs a batch with its records in turn, -j1).
  const std::size_t kBatchRecords = a.quick ? 10 : 50, kBatchSamples = 10000;
  ChildRun single_best, batch_best;
  {
    std::vector<std::string> batch_args = {a.sdof_id, "-j1", "--json"};
    for (std::size_t i = 0; i < kBatchRecords; ++i) {
      Case c;
      c.samples = kBatchSamples;
      c.zeta = 0.02;
      c.file = dir / fmt("batch_%02zu.csv", i);
      if (!write_decay_csv(c)) {
        std::fprintf(stderr, "cannot write %s\n", c.file.c_str());
        return 1;
      }
      batch_args.push_back(c.file.string());
    }
    std::vector<ChildRun> singles, batches;
    for (int r = 0; r < std::max(3, a.repeats); ++r) {
      singles.push_back(run_child({a.sdof_id, batch_args[3], "--json"}, dir / "sdof.out"));
      batches.push_back(run_child(batch_args, dir / "sdof.out"));
      if (!singles.back().ok || !batches.back().ok) {
        std::fprintf(stderr, "  batch run failed (exit %d / %d)\n", singles.back().exit_code,
                     batches.back().exit_code);
        problems = true;
      }
    }
    single_best = best_of(singles);
    batch_best = best_of(batches);
    std::fprintf(stderr,
                 "batch: %zu records of %zu samples in one process %.3f s, one alone %.3f s\n",
                 kBatchRecords, kBatchSamples, batch_best.wall_s, single_best.wall_s);
    for (std::size_t i = 3; i < batch_args.size() && !a.keep_files; ++i)
      fs::remove(batch_args[i], ec);
  }
  std::vector<ChildRun> starts;
  for (int r = 0; r < small_reps(0, a.repeats); ++r)
    starts.push_back(run_child({a.sdof_id, "--version"}, dir / "version.out"));
  const ChildRun start_best = best_of(starts);

  if (a.keep_files) {
    std::fprintf(stderr, "kept the files in %s\n", dir.c_str());
  } else {
    fs::remove_all(dir, ec);
  }
  const double total_s = seconds_since(wall0);
  const std::string load_end = loadavg();

  // ---- Tables.
  std::string md = "## Speed and memory\n\n";
  md +=
      fmt("`sdof-id FILE --json` (sdof-id %s) end to end against `%s -c \"import sys, pandas; "
          "pandas.read_csv(sys.argv[1])\" FILE` on the same file, side by side (alternating runs; "
          "best of %d "
          "runs up to 2 M samples, 1 run above, sdof-id's best of %d up to 100 k samples; the "
          "in-process stages best of %d at every size), "
          "warm page cache; %.0f s in all; load average %s "
          "at the start, "
          "%s at the end (the machine is shared: wall times include waiting for a core, CPU times "
          "do not).\n\n",
          version.ok ? version.output.substr(0, version.output.find('\n')).c_str() : "?",
          a.python.c_str(), a.repeats, small_reps(0, a.repeats), a.repeats, total_s,
          load_start.c_str(), load_end.c_str());
  md +=
      "Files: `time_s,accel_ms2` rows written with `%.6f,%.7f` (about 22 bytes a row) from "
      "simulate_free_decay: "
      "fs = 10 kHz, f_n = 50 Hz, SNR 40 dB. *common*: zeta = 0.02, the decay ends in the noise "
      "after about "
      "0.7 s and the rest of the record is noise; *hard*: zeta set so that the envelope falls to "
      "30 % at the end "
      "of the record (it rings through the whole record). sdof-id s: the best run, (median): "
      "the typical one. Peak RSS: ru_maxrss of the child from wait4; page faults: its ru_minflt, "
      "the fewest and the most over the runs (a first touch of a 4 KiB page costs some "
      "microseconds here). CPU: user + system time of the child.";
  if (have_pandas)
    md += fmt(" `python3 -c \"import sys, pandas\"` alone takes %.3f s (CPU %.3f s), %.0f MB.",
              import_best.wall_s, import_best.user_s, import_best.max_rss_mb);
  else
    md += " **pandas is not available here: no side-by-side numbers.**";
  md += "\n\n";
  MarkdownTable t({"N", "case", "file MB", "sdof-id s", "(median)", "CPU s", "pandas s", "CPU s",
                   "sdof-id / pandas (wall)", "(CPU)", "ns/sample", "peak RSS MB", "RSS / file",
                   "page faults", "pandas RSS MB", "check"});
  for (const Row& r : rows) {
    const double mb = static_cast<double>(r.c.bytes) / 1e6;
    const std::string check = r.problem.empty() ? fmt("f_n %+.1e, zeta %+.1e", r.cli_fn / kFn - 1.0,
                                                      r.cli_zeta / r.c.zeta - 1.0)
                                                : "**" + r.problem + "**";
    const std::string faults = r.sdof.minor_faults < 0 ? "-"
                               : r.sdof.max_faults == r.sdof.minor_faults
                                   ? fmt("%ld", r.sdof.minor_faults)
                                   : fmt("%ld-%ld", r.sdof.minor_faults, r.sdof.max_faults);
    t.add({human_n(r.c.samples), r.c.name, fmt("%.1f", mb), cell(r.sdof.wall_s, "%.3f"),
           cell(r.sdof.median_wall_s, "%.3f"), cell(r.sdof.user_s, "%.3f"),
           cell(r.pandas.wall_s, "%.3f"), cell(r.pandas.user_s, "%.3f"),
           cell(r.sdof.wall_s / r.pandas.wall_s, "%.2f"),
           cell(r.sdof.user_s / r.pandas.user_s, "%.2f"),
           cell(1e9 * r.sdof.wall_s / double(r.c.samples), "%.0f"), cell(r.sdof.max_rss_mb, "%.0f"),
           cell(r.sdof.max_rss_mb * 1048576.0 / double(r.c.bytes), "%.2f"), faults,
           cell(r.pandas.max_rss_mb, "%.0f"), check});
  }
  md += t.str() + "\n";
  md +=
      "`check`: relative error of the CLI's f_n and zeta against the truth (a wrong answer is "
      "flagged).\n\n";
  md +=
      "Where the time goes, in-process (the library's stages as identify_file runs them; best of "
      "the same runs): "
      "read_csv = parse, to_time_record = preprocess, identify_free_decay = identify; shares of "
      "their sum. "
      "identify_free_decay's fit uses a second thread. These run in the benchmark's own process, "
      "after earlier runs: its FFT plans are cached, as in a batch. The parse throughput is "
      "measured apart, as sdof-id reads a file: read_csv alone in a fresh process (`bench_speed "
      "--parse-once FILE`), best of " +
      std::to_string(kParseRepeats) +
      ", MB/s = file bytes over its wall time; read_csv is single-threaded (its CPU time is "
      "given).\n\n";
  MarkdownTable st({"N", "case", "parse s", "parse CPU s", "fresh-process parse MB/s",
                    "(by CPU time)", "preprocess s", "identify s", "identify CPU s",
                    "parse / preprocess / identify %", "rest of sdof-id s"});
  for (const Row& r : rows) {
    const double mb = static_cast<double>(r.c.bytes) / 1e6;
    const double sum = r.stages.parse_s + r.stages.prep_s + r.stages.fit_s;
    st.add({human_n(r.c.samples), r.c.name, cell(r.stages.parse_s, "%.3f"),
            cell(r.stages.parse_cpu_s, "%.3f"), cell(mb / r.stages.fresh_parse_s, "%.0f"),
            cell(mb / r.stages.fresh_parse_cpu_s, "%.0f"), cell(r.stages.prep_s, "%.4f"),
            cell(r.stages.fit_s, "%.3f"), cell(r.stages.fit_cpu_s, "%.3f"),
            fmt("%.0f / %.0f / %.0f", 100 * r.stages.parse_s / sum, 100 * r.stages.prep_s / sum,
                100 * r.stages.fit_s / sum),
            cell(r.sdof.wall_s - sum, "%.3f")});
  }
  md += st.str() + "\n";
  md +=
      "\"rest of sdof-id\": end-to-end wall time minus the in-process stages: process start, "
      "the first identification's one-off costs (FFTW planning, first touch of fresh memory), "
      "JSON output; negative values are timing noise between the runs.\n\n";
  md +=
      fmt("One-off costs of a process: `sdof-id --version` takes %.1f ms (wall, best of %zu). "
          "%zu records of %zu samples (common case) in one `sdof-id -j1 --json` take %.3f s, "
          "%.1f ms a record, against %.1f ms for one such record alone: the rest, %.1f ms, is "
          "paid once a process.\n\n",
          1e3 * start_best.wall_s, starts.size(), kBatchRecords, kBatchSamples, batch_best.wall_s,
          1e3 * batch_best.wall_s / kBatchRecords, 1e3 * single_best.wall_s,
          1e3 * (single_best.wall_s - batch_best.wall_s / kBatchRecords));

  // ---- Targets.
  auto find = [&](std::size_t n, const char* name) -> const Row* {
    for (const Row& r : rows)
      if (r.c.samples == n && r.c.name == name) return &r;
    return nullptr;
  };
  MarkdownTable tt({"target", "measured", "verdict"});
  const auto both = [](bool wall, bool cpu) {
    if (wall && cpu) return std::string("met");
    if (!wall && !cpu) return std::string("**NOT met**");
    return std::string(wall ? "met by wall time, **not by CPU time**"
                            : "met by CPU time, **not by wall time**");
  };
  for (const char* name : {"common", "hard"}) {
    if (const Row* r = find(2000000, name); r && have_pandas) {
      const double ratio = r->sdof.wall_s / r->pandas.wall_s,
                   cpu = r->sdof.user_s / r->pandas.user_s;
      tt.add({fmt("end to end at 2 M samples (%s) <= 0.5 x pandas", name),
              fmt("wall %.3f s / %.3f s = %.2f x; CPU %.3f s / %.3f s = %.2f x", r->sdof.wall_s,
                  r->pandas.wall_s, ratio, r->sdof.user_s, r->pandas.user_s, cpu),
              both(ratio <= 0.5, cpu <= 0.5)});
    }
  }
  {
    double worst = 0;
    std::string where;
    for (const Row& r : rows) {
      if (r.c.samples < 1000000) continue;
      const double q = r.sdof.max_rss_mb * 1048576.0 / double(r.c.bytes);
      if (q > worst) worst = q, where = human_n(r.c.samples) + " " + r.c.name;
    }
    if (!where.empty())
      tt.add({"peak RSS <= 2 x file size (N >= 1 M)",
              fmt("worst %.2f x (%s)", worst, where.c_str()),
              worst <= 2.0 ? "met" : "**NOT met**"});
  }
  // Smallest and largest time per sample over the rows of case `name` from `from` samples up,
  // with the time of a row given by `seconds` (NaN: the row is left out).
  struct PerSample {
    double lo = INFINITY, hi = 0;
    std::size_t nlo = 0, nhi = 0, count = 0;
  };
  const auto per_sample = [&rows](const char* name, std::size_t from, auto seconds) {
    PerSample out;
    for (const Row& r : rows) {
      const double t = seconds(r);
      if (r.c.name != name || r.c.samples < from || !std::isfinite(t)) continue;
      const double ns = 1e9 * t / double(r.c.samples);
      ++out.count;
      if (ns < out.lo) out.lo = ns, out.nlo = r.c.samples;
      if (ns > out.hi) out.hi = ns, out.nhi = r.c.samples;
    }
    return out;
  };
  // Time per sample: the target over 100 k .. the largest N, and (to tell a fixed start-up cost
  // from growth that is worse than linear) over 1 M .. the largest N.
  for (const std::size_t from : {std::size_t{100000}, std::size_t{1000000}}) {
    for (const char* name : {"common", "hard"}) {
      const PerSample w = per_sample(name, from, [](const Row& r) { return r.sdof.wall_s; });
      const PerSample c = per_sample(name, from, [](const Row& r) {
        return std::isfinite(r.sdof.wall_s) ? r.sdof.user_s : kNaN;
      });
      if (w.count < 2) continue;
      // Falling time per sample is a fixed cost spread over more samples, rising is growth.
      const bool falling = w.nhi < w.nlo;
      tt.add({fmt("time per sample roughly constant from %s up (%s; max / min <= 2)",
                  human_n(from).c_str(), name),
              fmt("wall %.0f ns (%s) .. %.0f ns (%s): %.2f x; CPU %.0f .. %.0f ns: %.2f x%s", w.lo,
                  human_n(w.nlo).c_str(), w.hi, human_n(w.nhi).c_str(), w.hi / w.lo, c.lo, c.hi,
                  c.hi / c.lo,
                  w.hi / w.lo > 2.0 && falling
                      ? " (largest at the smallest N: a fixed cost, not growth with N)"
                      : ""),
              both(w.hi / w.lo <= 2.0, c.hi / c.lo <= 2.0)});
    }
  }
  // The same over the library's own pipeline in one process (what lab software that links
  // libsdofid pays a record: no process start; FFT plans cached, as in a batch).
  for (const char* name : {"common", "hard"}) {
    const PerSample w = per_sample(name, 100000, [](const Row& r) {
      return r.stages.parse_s + r.stages.prep_s + r.stages.fit_s;
    });
    if (w.count < 2) continue;
    tt.add({fmt("(the library in one process) time per sample from 100 k up (%s; max / min <= 2)",
                name),
            fmt("read_csv + to_time_record + identify_free_decay, wall: %.0f ns (%s) .. %.0f ns "
                "(%s): %.2f x",
                w.lo, human_n(w.nlo).c_str(), w.hi, human_n(w.nhi).c_str(), w.hi / w.lo),
            w.hi / w.lo <= 2.0 ? "met" : "**NOT met**"});
  }
  {
    double worst = INFINITY, worst_cpu = INFINITY;
    std::string where;
    for (const Row& r : rows) {
      if (r.c.samples < 1000000) continue;
      const double mbs = static_cast<double>(r.c.bytes) / 1e6 / r.stages.fresh_parse_s;
      if (mbs < worst) worst = mbs, where = human_n(r.c.samples) + " " + r.c.name;
      worst_cpu =
          std::min(worst_cpu, static_cast<double>(r.c.bytes) / 1e6 / r.stages.fresh_parse_cpu_s);
    }
    if (!where.empty())
      tt.add({"CSV parsing >= 300 MB/s on one core (N >= 1 M; read_csv in a fresh process)",
              fmt("slowest %.0f MB/s by wall time, %.0f MB/s by CPU time (%s)", worst, worst_cpu,
                  where.c_str()),
              both(worst >= 300, worst_cpu >= 300)});
  }
  md += "### Targets\n\n" +
        (tt.empty() ? std::string("(too few sizes for the targets)\n") : tt.str()) + "\n";
  // Marginal cost per sample between successive sizes: constant if the pipeline is O(N), whatever
  // fixed cost the smallest sizes carry.
  {
    std::string lines;
    for (const char* name : {"common", "hard"}) {
      std::vector<const Row*> rs;
      for (const Row& r : rows)
        if (r.c.name == name && r.c.samples >= 100000 && std::isfinite(r.sdof.wall_s))
          rs.push_back(&r);
      if (rs.size() < 3) continue;
      std::sort(rs.begin(), rs.end(),
                [](const Row* x, const Row* y) { return x->c.samples < y->c.samples; });
      std::string list;
      double lo = INFINITY, hi = 0;
      for (std::size_t i = 1; i < rs.size(); ++i) {
        const double ns = 1e9 * (rs[i]->sdof.wall_s - rs[i - 1]->sdof.wall_s) /
                          double(rs[i]->c.samples - rs[i - 1]->c.samples);
        list += fmt("%s%.0f", i > 1 ? ", " : "", ns);
        lo = std::min(lo, ns);
        hi = std::max(hi, ns);
      }
      const double first = 1e9 * (rs[1]->sdof.wall_s - rs[0]->sdof.wall_s) /
                           double(rs[1]->c.samples - rs[0]->c.samples);
      const double fixed_ms = 1e3 * rs[0]->sdof.wall_s - 1e-6 * first * double(rs[0]->c.samples);
      lines += fmt("- %s: %s ns (max / min %.2f x); fixed cost at %s: %.0f ms of the %.0f ms\n",
                   name, list.c_str(), lo > 0 ? hi / lo : NAN, human_n(rs[0]->c.samples).c_str(),
                   fixed_ms, 1e3 * rs[0]->sdof.wall_s);
    }
    if (!lines.empty()) {
      md +=
          "Marginal time per sample, (t(N2) - t(N1)) / (N2 - N1) between successive sizes from "
          "100 k up (wall time): a constant marginal cost means an O(N) pipeline; a falling time "
          "per sample at small N is a fixed cost (t at the smallest N less that many samples at "
          "the first marginal cost: process start, see above, and the one-off work of an "
          "identification that does not grow with N: spectra of at most 2^16 samples, FFT "
          "plans, the fit's start search and its subset fit).\n\n" +
          lines + "\n";
    }
  }
  if (!a.large) md += "The 2*10^7-sample size (440 MB) was not run (bench_speed --large).\n\n";

  // ---- Plot: time per sample against N.
  if (!a.svg_dir.empty()) {
    SvgChart c;
    c.title = "Time per sample against record length";
    c.x_label = "samples N";
    c.y_label = "time per sample, ns";
    c.log_x = c.log_y = true;
    // Solid: wall time; dashed: CPU time of the same runs; dotted-looking thin: in-process stages.
    auto add = [&](const std::string& label, auto value, const char* name, const char* color,
                   bool dashed, bool markers) {
      SvgSeries s;
      s.label = label;
      s.color = color;
      s.dashed = dashed;
      s.markers = markers;
      for (const Row& r : rows) {
        if (r.c.name != name) continue;
        s.x.push_back(static_cast<double>(r.c.samples));
        s.y.push_back(1e9 * value(r) / static_cast<double>(r.c.samples));
      }
      c.series.push_back(s);
    };
    const auto wall = [](const Row& r) { return r.sdof.wall_s; };
    const auto cpu = [](const Row& r) { return r.sdof.user_s; };
    add("sdof-id, common (wall)", wall, "common", "#1f77b4", false, true);
    add("sdof-id, common (CPU)", cpu, "common", "#1f77b4", true, false);
    add("sdof-id, hard (wall)", wall, "hard", "#d62728", false, true);
    add("sdof-id, hard (CPU)", cpu, "hard", "#d62728", true, false);
    if (have_pandas) {
      add(
          "pandas.read_csv (wall)", [](const Row& r) { return r.pandas.wall_s; }, "common",
          "#9467bd", false, true);
    }
    add(
        "in-process read_csv", [](const Row& r) { return r.stages.parse_s; }, "common", "#8c564b",
        false, true);
    add(
        "in-process identify, common", [](const Row& r) { return r.stages.fit_s; }, "common",
        "#17becf", true, true);
    add(
        "in-process identify, hard", [](const Row& r) { return r.stages.fit_s; }, "hard", "#ff7f0e",
        true, true);
    const std::string path = a.svg_dir + "/speed_time_per_sample.svg";
    if (!write_file(path, render_svg({c}, 760, 440))) {
      std::fprintf(stderr, "cannot write %s\n", path.c_str());
      problems = true;
    }
    md += "![time per sample against N](speed_time_per_sample.svg)\n\n";
  }
  if (!a.markdown.empty()) {
    if (!write_file(a.markdown, md)) {
      std::fprintf(stderr, "cannot write %s\n", a.markdown.c_str());
      problems = true;
    }
  } else {
    std::fputs(md.c_str(), stdout);
  }
  // --check (the CTest smoke run): every run succeeded with the right answer.
  if (a.check && problems) std::fprintf(stderr, "CHECK FAILED: see PROBLEM lines above\n");
  return problems ? 1 : 0;
}
