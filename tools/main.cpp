// sdof-id: identify f_n and zeta of a single-degree-of-freedom oscillator from a record.
// Option parsing and printing only; every number comes from libsdofid.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <expected>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "heap.hpp"
#include "progress.hpp"
#include "sdofid/pipeline/batch.hpp"
#include "sdofid/output/plot.hpp"
#include "sdofid/sdofid.hpp"

namespace {

std::optional<sdofid::Band> parse_band(const std::string& s) {
  const auto colon = s.find(':');
  if (colon == std::string::npos) return std::nullopt;
  try {
    std::size_t used1 = 0, used2 = 0;
    const std::string a = s.substr(0, colon), b = s.substr(colon + 1);
    const double lo = std::stod(a, &used1), hi = std::stod(b, &used2);
    if (used1 != a.size() || used2 != b.size() || !(lo >= 0) || !(hi > lo)) return std::nullopt;
    return sdofid::Band{lo, hi};
  } catch (...) {
    return std::nullopt;
  }
}

// --model NAME into the options: true when NAME is empty (not given: the file's shape) or a
// known shape.
bool set_model(const std::string& name, sdofid::IdentifyOptions& options) {
  if (name.empty()) return true;
  options.model = sdofid::parse_frf_model(name);
  return options.model.has_value();
}

int usage_error(const std::string& message) {
  std::cerr << "sdof-id: error: " << message << "\n";
  return static_cast<int>(sdofid::ExitCode::kUsage);
}

namespace fs = std::filesystem;

bool ends_with_slash(const std::string& s) {
  return !s.empty() && s.back() == '/';
}

// The records named on the command line: a directory, with or without a trailing '/', stands
// for every record in it (list_records), sorted; anything else is taken as a record.
sdofid::Expected<std::vector<fs::path>> expand_inputs(const std::vector<std::string>& args,
                                                      bool& any_directory) {
  std::vector<fs::path> out;
  for (const std::string& a : args) {
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      any_directory = true;
      auto list = sdofid::list_records(a);
      if (!list) return std::unexpected(list.error());
      out.insert(out.end(), list->begin(), list->end());
    } else {
      out.emplace_back(a);
    }
  }
  return out;
}

// Where the SVG of record `input` goes when --plot names a directory: DIR/<stem>.svg, with
// -2, -3, ... for stems already taken.
fs::path plot_path_in(const fs::path& dir, const fs::path& input,
                      std::map<std::string, int>& taken) {
  std::string stem = input.stem().string();
  if (stem.empty()) stem = "record";
  const int n = ++taken[stem];
  return dir / (n == 1 ? stem + ".svg" : stem + "-" + std::to_string(n) + ".svg");
}

// Writes an output file whole or not at all; false (with a message) on failure.
bool write_output(const fs::path& path, const std::string& content, const char* what) {
  auto ok = sdofid::write_file_atomic(path, content);
  if (!ok) {
    std::cerr << "sdof-id: error: " << what << ": " << ok.error().to_string() << "\n";
    return false;
  }
  return true;
}
// What the command line holds, before it is checked.
struct Args {
  std::vector<std::string> files;
  sdofid::FileOptions fo;
  bool json = false;
  bool quiet = false;
  std::string band, model, window, plot, summary, report;
  std::optional<double> mass, fs;
  std::optional<std::size_t> block, hit;
  unsigned jobs = 0;
};

// --kind (a route name of sdofid::parse_route; another is a usage error, CLI11's check) and
// --frf.
void add_route_options(CLI::App& app, sdofid::FileOptions& fo) {
  app.add_option_function<std::string>(
         "--kind", [&fo](const std::string& name) { fo.kind = sdofid::parse_route(name); },
         "force the route: free_decay, frf, sweep, impact, ambient (default: chosen from the "
         "record)")
      ->check(CLI::IsMember({"free_decay", "frf", "sweep", "impact", "ambient"}));
  app.add_flag("--frf", fo.frf, "identify in the frequency domain (FRF tables, sweeps)");
}

void add_record_options(CLI::App& app, Args& a) {
  app.add_option("files", a.files,
                 "record(s): CSV time record, CSV FRF table, or UFF dataset 58; DIR/ (with the "
                 "slash) for every *.csv, *.uff and *.unv in DIR")
      ->required();
  app.add_flag("--json", a.json,
               "print JSON on stdout: one object for one record, one line per record (JSON "
               "Lines, failures as {\"error\": ...}) for several");
  app.add_option("--column", a.fo.column, "the response column (name or 1-based index)");
  app.add_option("--fs", a.fs, "sample rate in Hz, for records without a time column")
      ->check(CLI::PositiveNumber);
  app.add_option("--band", a.band, "analyse only F1:F2 Hz (choose one mode)");
  app.add_option("--mass", a.mass, "known mass in kg: also report stiffness k and damping c")
      ->check(CLI::PositiveNumber);
  add_route_options(app, a.fo);
  app.add_option("--model", a.model,
                 "FRF shape: receptance, mobility, accelerance, base-relative, transmissibility, "
                 "eccentric-mass, transmitted-force, seismometer, accelerometer (default: "
                 "the shape the file states by its names, units or UFF header, else the one "
                 "of least BIC; sweeps: receptance)");
  app.add_option("--input", a.fo.input, "sweep: the input column (default: first after time)");
  app.add_option("--output", a.fo.output, "sweep: the output column (default: the next one)");
  app.add_option("--block", a.block, "UFF: the 1-based dataset-58 block")
      ->check(CLI::PositiveNumber);
  app.add_option("--variable", a.fo.variable,
                 "MAT-files: the variable, struct or struct.field to read (default: by name and shape)");
  app.add_option("--window", a.window, "time records: analyse only START:END s of the record");
  app.add_option("--hit", a.hit,
                 "records with several decays (hits): identify only the 1-based hit N "
                 "(default: every hit, pooled)")
      ->check(CLI::PositiveNumber);
  app.add_option("--max-iterations", a.fo.identify.max_iterations, "iteration limit of the fits")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

void add_output_options(CLI::App& app, Args& a) {
  app.add_option("--plot", a.plot,
                 "write the plots as SVG: FILE.svg for one record; with several records a "
                 "directory, one DIR/<name>.svg per record");
  app.add_option("--summary", a.summary,
                 "write one CSV row per record (file, kind, f_n, zeta, their std, method, R^2, "
                 "status, error)");
  app.add_option("--report", a.report,
                 "write a self-contained HTML page: the table of records and their plots");
  app.add_option("--jobs,-j", a.jobs, "records identified in parallel (default: one per core)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet,-q", a.quiet, "no progress line on stderr");
  app.footer(
      "Several records print one line each (file, kind, f_n +- std, zeta +- std, R^2, status).\n"
      "Exit codes: 0 every record identified; 1 internal error; 2 bad command line; 3 a record\n"
      "or an output cannot be read or written; 4 malformed record; 5 no identifiable\n"
      "oscillator; 6 identified but suspect (numbers printed, the warnings say why). With\n"
      "several records: the largest code among the records.");
}

// The checked options into a.fo; the exit code of a usage error, or nothing.
std::optional<int> check_options(Args& a) {
  sdofid::IdentifyOptions& id = a.fo.identify;
  if (!a.band.empty()) {
    id.band = parse_band(a.band);
    if (!id.band)
      return usage_error("--band wants F1:F2 in Hz with 0 <= F1 < F2, got '" + a.band + "'");
  }
  if (!a.window.empty()) {
    const auto w = parse_band(a.window);
    if (!w)
      return usage_error("--window wants START:END in s with 0 <= START < END, got '" +
                         a.window + "'");
    id.window_s = std::pair{w->low_hz, w->high_hz};
  }
  id.hit = a.hit;
  if (!set_model(a.model, id))
    return usage_error("unknown --model '" + a.model + "' (see sdof-id --help)");
  id.mass_kg = a.mass;
  a.fo.sample_rate_hz = a.fs;
  a.fo.block = a.block;
  return std::nullopt;
}

// Where the files the run writes go.
struct OutputPlan {
  std::vector<fs::path> plot_paths;  ///< one per record, or the one --plot FILE
  bool plot_dir = false;             ///< --plot names a directory
};

std::expected<OutputPlan, int> plan_plots(const Args& a, const std::vector<fs::path>& inputs,
                                     bool batch) {
  OutputPlan plan;
  if (a.plot.empty()) return plan;
  for (const fs::path& in : inputs) {
    if (sdofid::same_file(a.plot, in))
      return std::unexpected(
          usage_error("refusing to overwrite the input " + in.string() + " with --plot"));
  }
  std::error_code ec;
  plan.plot_dir = batch || ends_with_slash(a.plot) || fs::is_directory(a.plot, ec);
  if (!plan.plot_dir) {
    plan.plot_paths.emplace_back(a.plot);
    return plan;
  }
  if (fs::exists(a.plot, ec) && !fs::is_directory(a.plot, ec))
    return std::unexpected(
        usage_error("--plot " + a.plot + ": with several records --plot names a directory"));
  std::map<std::string, int> taken;
  for (const fs::path& in : inputs) plan.plot_paths.push_back(plot_path_in(a.plot, in, taken));
  return plan;
}

// Output files: never one of the inputs, never the same file twice.
std::expected<OutputPlan, int> plan_outputs(const Args& a, const std::vector<fs::path>& inputs,
                                       bool batch) {
  auto plan = plan_plots(a, inputs, batch);
  if (!plan) return plan;
  std::vector<std::pair<fs::path, std::string>> outputs;  // path, option
  for (const fs::path& p : plan->plot_paths) outputs.emplace_back(p, "--plot");
  if (!a.summary.empty()) outputs.emplace_back(a.summary, "--summary");
  if (!a.report.empty()) outputs.emplace_back(a.report, "--report");
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    for (const fs::path& in : inputs) {
      if (sdofid::same_file(outputs[k].first, in))
        return std::unexpected(usage_error("refusing to overwrite the input " + in.string() +
                                           " with " + outputs[k].second));
    }
    for (std::size_t m = 0; m < k; ++m) {
      if (sdofid::same_file(outputs[k].first, outputs[m].first))
        return std::unexpected(usage_error(outputs[m].second + " and " + outputs[k].second +
                                           " both write " + outputs[k].first.string()));
    }
  }
  return plan;
}

// One record: the output as it always was (README "Output"); a suspect result's reasons on
// stderr, one "sdof-id: suspect: ..." line each (stderr holds only sdof-id lines).
void print_one(const sdofid::BatchItem& item, bool json) {
  if (!item.result) {
    sdofid::Error err = item.result.error();
    if (err.file.empty()) err.file = item.path.string();
    std::cerr << "sdof-id: error: " << err.to_string() << "\n";
    if (json) std::cout << sdofid::error_to_json(err, -1) << "\n";
    return;
  }
  std::cout << (json ? sdofid::to_json(*item.result, 2) + "\n"
                     : sdofid::format_report(*item.result));
  if (item.result->status != sdofid::Status::kSuspect) return;
  std::cerr << "sdof-id: the result is suspect (exit code 6), the numbers are printed\n";
  for (const sdofid::Suspicion s : item.result->suspicions)
    std::cerr << "sdof-id: " << sdofid::suspicion_text(s) << "\n";
}

// Several records: a line each (JSON Lines or the table), and the tally on stderr.
void print_batch(const std::vector<sdofid::BatchItem>& items, bool json, int worst) {
  if (json) {
    for (const auto& item : items) std::cout << sdofid::batch_json_line(item) << "\n";
  } else {
    std::size_t width = 4;
    for (const auto& item : items) width = std::max(width, item.path.string().size());
    std::cout << sdofid::format_batch_header(width) << "\n";
    for (const auto& item : items) std::cout << sdofid::format_batch_line(item, width) << "\n";
  }
  std::cout.flush();
  if (worst == 0) return;
  std::size_t failed = 0, suspect = 0;
  for (const auto& item : items) {
    failed += item.result ? 0 : 1;
    suspect += item.result && item.result->status == sdofid::Status::kSuspect ? 1 : 0;
  }
  std::cerr << "sdof-id: " << failed << " of " << items.size() << " records failed";
  if (suspect > 0) std::cerr << ", " << suspect << " suspect";
  std::cerr << " (exit code " << worst << ")\n";
}

// The output files, each written whole or not at all; false when one could not be.
bool write_outputs(const Args& a, const OutputPlan& plan,
                   const std::vector<sdofid::BatchItem>& items) {
  bool written = true;
  if (!plan.plot_paths.empty()) {
    bool dir_ok = true;
    if (plan.plot_dir) {
      std::error_code ec;
      fs::create_directories(a.plot, ec);
      if (ec) {
        std::cerr << "sdof-id: error: --plot: cannot create the directory " << a.plot << ": "
                  << ec.message() << "\n";
        dir_ok = written = false;
      }
    }
    for (std::size_t k = 0; dir_ok && k < items.size(); ++k) {
      if (items[k].result)
        written = write_output(plan.plot_paths[k], items[k].svg, "--plot") && written;
    }
  }
  if (!a.summary.empty())
    written &= write_output(a.summary, sdofid::summary_csv(items), "--summary");
  if (!a.report.empty())
    written &= write_output(a.report, sdofid::html_report(items, "sdof-id report"), "--report");
  return written;
}

}  // namespace

int main(int argc, char** argv) try {
  sdofid::cli::prepare_heap();
  CLI::App app{
      "sdof-id: identify the natural frequency and damping ratio of a single-degree-"
      "of-freedom oscillator from a free decay, an FRF table or a swept-sine record.",
      "sdof-id"};
  app.set_version_flag("--version", std::string(sdofid::kVersion));
  Args a;
  add_record_options(app, a);
  add_output_options(app, a);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    return usage_error(e.what() + std::string(" (see sdof-id --help)"));
  }
  if (auto bad = check_options(a)) return *bad;

  bool any_directory = false;
  auto inputs = expand_inputs(a.files, any_directory);
  if (!inputs) {
    std::cerr << "sdof-id: error: " << inputs.error().to_string() << "\n";
    return static_cast<int>(sdofid::exit_code_for(inputs.error().code));
  }
  const bool batch = inputs->size() > 1 || any_directory;
  const auto plan = plan_outputs(a, *inputs, batch);
  if (!plan) return plan.error();

  // Identify, in parallel over the records.
  std::optional<sdofid::PlotOptions> plot_options;
  if (!a.plot.empty() || !a.report.empty()) plot_options.emplace();
  sdofid::remove_partial_output_on_signal();
  sdofid::cli::Progress progress(!a.quiet && sdofid::cli::stderr_is_terminal(), inputs->size(),
                                 inputs->empty() ? std::string() : inputs->front().string());
  const auto items = sdofid::identify_batch(
      *inputs, a.fo, a.jobs,
      [&](const sdofid::BatchProgress& p) { progress.update(p.done, p.failed); }, plot_options);
  progress.finish();

  int worst = sdofid::batch_exit_code(items);
  if (batch) {
    print_batch(items, a.json, worst);
  } else {
    print_one(items.front(), a.json);
    std::cout.flush();
  }
  if (!write_outputs(a, *plan, items)) worst = std::max(worst, static_cast<int>(sdofid::ExitCode::kIo));
  return worst;
} catch (const std::exception& e) {
  std::cerr << "sdof-id: internal error: " << e.what() << "\n";
  return static_cast<int>(sdofid::ExitCode::kInternal);
}
