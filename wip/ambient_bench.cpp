// Monte Carlo of the ambient estimators (whittle_psd, random_decrement) against the record
// length in correlation times alpha = zeta w_n T and zeta; and the speed of a long record
// against reading it. Writes a markdown section (bench/RESULTS.md, "Ambient records").
//
//   bench_ambient [--quick] [--reps M] [--speed-file F.csv] [--markdown OUT.md]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "sdofid/io/csv.hpp"
#include "sdofid/model/simulate.hpp"
#include "sdofid/pipeline/ambient.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Tally {
  std::vector<double> zeta_err, fn_err;
  int covered_zeta = 0, covered_fn = 0, failed = 0, suspect = 0, runs = 0;
  double seconds = 0.0;
};

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double e : v) s += e * e;
  return v.empty() ? NAN : std::sqrt(s / static_cast<double>(v.size()));
}
double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double e : v) s += e;
  return v.empty() ? NAN : s / static_cast<double>(v.size());
}

void run_point(double zeta, double alpha, int reps, std::map<std::string, Tally>& t) {
  const double fn = 10.0, fs = 20.0 * fn;
  for (int r = 0; r < reps; ++r) {
    sdofid::AmbientSimulation s;
    s.modes = {{fn, zeta, {1.0}}};
    s.sample_rate_hz = fs;
    s.samples = static_cast<std::size_t>(alpha / (zeta * 2.0 * std::numbers::pi * fn) * fs);
    s.noise_relative = 0.05;
    s.quantity = r % 2 ? sdofid::Quantity::kVelocity : sdofid::Quantity::kDisplacement;
    s.seed = 1000 + static_cast<std::uint64_t>(r);
    const auto rec = sdofid::simulate_ambient(s);
    const std::size_t ch[] = {0};
    const auto t0 = Clock::now();
    auto id = sdofid::identify_ambient(rec, ch);
    const double sec = std::chrono::duration<double>(Clock::now() - t0).count();
    for (const char* m : {"whittle_psd", "random_decrement", "recommended"}) {
      Tally& k = t[m];
      ++k.runs;
      k.seconds += sec;
      if (!id) {
        ++k.failed;
        continue;
      }
      const sdofid::Estimate* e = nullptr;
      if (std::string(m) == "recommended") e = &id->recommended;
      for (const auto& x : id->estimates) if (x.method == m) e = &x;
      if (e == nullptr || !e->valid || !std::isfinite(e->damping_ratio)) {
        ++k.failed;
        continue;
      }
      if (id->status == sdofid::Status::kSuspect) ++k.suspect;
      const double ez = e->damping_ratio / zeta - 1.0, ef = e->natural_frequency_hz / fn - 1.0;
      k.zeta_err.push_back(ez);
      k.fn_err.push_back(ef);
      k.covered_zeta += std::abs(e->damping_ratio - zeta) <= 1.96 * e->damping_ratio_std;
      k.covered_fn += std::abs(e->natural_frequency_hz - fn) <= 1.96 * e->natural_frequency_hz_std;
    }
  }
}

std::string row(double zeta, double alpha, const std::string& m, const Tally& k) {
  char buf[400];
  const double ok = static_cast<double>(k.zeta_err.size());
  std::snprintf(buf, sizeof buf,
                "| %.3g | %.0f | %s | %.1f | %.1f | %.1f | %.1f | %.0f | %.0f | %d / %d | %d | %.0f |\n",
                zeta, alpha, m.c_str(), 100 * mean(k.zeta_err), 100 * rms(k.zeta_err),
                100 * mean(k.fn_err), 100 * rms(k.fn_err), ok > 0 ? 100 * k.covered_zeta / ok : NAN,
                ok > 0 ? 100 * k.covered_fn / ok : NAN, k.failed, k.runs, k.suspect,
                1e3 * k.seconds / std::max(1, k.runs));
  return buf;
}

// A long record written as CSV (time + 3 channels), then: reading it (read_csv +
// to_time_record) against identifying it (identify_ambient on the 3 channels) in process.
std::string speed(const std::string& path, double hours) {
  const double fs = 1000.0;
  const auto n = static_cast<std::size_t>(hours * 3600.0 * fs);
  {
    sdofid::AmbientSimulation s;
    s.modes = {{12.0, 0.02, {1.0, 0.7, -0.4}}, {31.0, 0.015, {0.5, -0.6, 0.8}}};
    s.sample_rate_hz = fs;
    s.samples = n;
    const auto rec = sdofid::simulate_ambient(s);
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) return "speed: cannot write " + path + "\n";
    std::fprintf(f, "time_s,a1,a2,a3\n");
    for (std::size_t i = 0; i < n; ++i) {
      std::fprintf(f, "%.4f,%.6g,%.6g,%.6g\n", rec.time_s[i], rec.channels[0].values[i],
                   rec.channels[1].values[i], rec.channels[2].values[i]);
    }
    std::fclose(f);
  }
  const auto t0 = Clock::now();
  auto table = sdofid::read_csv(path);
  if (!table) return "speed: " + table.error().message + "\n";
  auto rec = sdofid::to_time_record(std::move(*table), {});
  if (!rec) return "speed: " + rec.error().message + "\n";
  const double read_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::size_t ch[] = {0, 1, 2};
  const auto t1 = Clock::now();
  auto id = sdofid::identify_ambient(*rec, ch);
  const double id_s = std::chrono::duration<double>(Clock::now() - t1).count();
  std::remove(path.c_str());
  char buf[600];
  std::snprintf(buf, sizeof buf,
                "| %.2f h x 3 channels at 1 kHz (%zu samples) | %.2f s | %.2f s | %.2f | %s |\n",
                hours, 3 * n, read_s, id_s, id_s / read_s,
                id ? (std::to_string(id->modes.size()) + " mode(s), f_n " +
                      std::to_string(id->recommended.natural_frequency_hz))
                         .c_str()
                   : id.error().message.c_str());
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  int reps = 40;
  std::string markdown, speed_file;
  double hours = 1.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") quick = true;
    else if (a == "--reps" && i + 1 < argc) reps = std::stoi(argv[++i]);
    else if (a == "--markdown" && i + 1 < argc) markdown = argv[++i];
    else if (a == "--speed-file" && i + 1 < argc) speed_file = argv[++i];
    else if (a == "--hours" && i + 1 < argc) hours = std::stod(argv[++i]);
  }
  if (quick) reps = 2;
  std::string out =
      "| zeta | alpha = zeta w_n T | estimator | bias zeta % | RMSE zeta % | bias f_n % | RMSE f_n % | "
      "cov zeta % | cov f_n % | failed / runs | suspect | ms a record |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  const std::vector<double> zetas = quick ? std::vector<double>{0.02} : std::vector<double>{0.005, 0.02, 0.1};
  const std::vector<double> alphas = quick ? std::vector<double>{100} : std::vector<double>{10, 100, 1000};
  for (double z : zetas) {
    for (double a : alphas) {
      std::map<std::string, Tally> t;
      run_point(z, a, reps, t);
      for (const char* m : {"whittle_psd", "random_decrement", "recommended"}) {
        out += row(z, a, m, t[m]);
        if (t[m].runs != reps) return 1;
      }
    }
  }
  if (!speed_file.empty()) {
    out += "\n| record | read (read_csv + to_time_record) | identify_ambient | ratio | result |\n"
           "| --- | --- | --- | --- | --- |\n";
    out += speed(speed_file, hours);
  }
  std::cout << out;
  if (!markdown.empty()) std::ofstream(markdown) << out;
  return 0;
}
