// False-alarm rate of every suspicion and warning under its null (issue 22 item 6): clean,
// seeded, single-mode records with white noise of each route (free decay, FRF table, swept
// sine), over a grid of f_n, zeta and SNR, identified with the defaults as a user's record
// would be (identify_free_decay; identify_frf with the shape not given; identify_sweep in the
// time domain). Counted per record: each Suspicion in Identification::suspicions, each warning
// (its text with the numbers replaced by '#', the first kTemplateChars characters: one template
// per rule), and each refusal (the error's text, likewise). A reason firing on more than 5 % of
// these records is a bug to fix or a threshold to justify.
//
//   bench_false_alarms [--reps M] [--markdown FILE]
//
// M records per grid point (default 6): 3 f_n x 3 zeta x 3 SNR x M per route (the sweeps: the
// two larger zeta only).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "sdofid/model/simulate.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/pipeline/qualify.hpp"

namespace {

constexpr double kZ95 = 1.959963984540054;
constexpr std::size_t kTemplateChars = 90;  // enough to tell the rules apart, short for a table
constexpr double kAlarmRate = 0.05;         // the issue's line: above it, a bug or a justification
constexpr double kFns[] = {2.0, 40.0, 900.0};       // Hz
constexpr double kZetas[] = {0.002, 0.02, 0.1};
constexpr double kSnrsDb[] = {20.0, 40.0, 60.0};    // peak amplitude over noise std

struct Counts {
  std::size_t records = 0, refused = 0, suspect = 0;
  std::map<std::string, std::size_t> reasons;  // "suspicion: code", "warning: template", ...
};

std::string templ(const std::string& text) {
  static const std::regex number(R"([-+]?[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?)");
  std::string t = std::regex_replace(text, number, "#");
  if (t.size() > kTemplateChars) t = t.substr(0, kTemplateChars) + "...";
  for (char& c : t)
    if (c == '|') c = '/';  // markdown cells
  return t;
}

void tally(const sdofid::Expected<sdofid::Identification>& id, Counts& c) {
  ++c.records;
  if (!id) {
    ++c.refused;
    ++c.reasons["refused: " + templ(id.error().message)];
    return;
  }
  if (id->status == sdofid::Status::kSuspect) ++c.suspect;
  for (sdofid::Suspicion s : id->suspicions)
    ++c.reasons["suspicion: " + std::string(sdofid::suspicion_code(s))];
  std::vector<std::string> seen;
  for (const std::string& w : id->warnings) {
    const std::string t = "warning: " + templ(w);
    if (std::find(seen.begin(), seen.end(), t) != seen.end()) continue;
    seen.push_back(t);
    ++c.reasons[t];
  }
}

// A displacement decay at fs = 25 f_n over 5 time constants (at most 20000 samples, at least 8
// cycles), amplitude 1, white noise 10^(-SNR / 20).
sdofid::TimeRecord decay(double fn, double zeta, double snr_db, std::uint64_t seed) {
  sdofid::DecaySimulation s;
  s.natural_frequency_hz = fn;
  s.damping_ratio = zeta;
  s.sample_rate_hz = 25.0 * fn;
  const double cycles = std::max(8.0, 5.0 / (2.0 * M_PI * zeta));
  s.samples = static_cast<std::size_t>(std::min(20000.0, cycles * 25.0));
  s.phase_rad = 0.7;
  s.noise_std = std::pow(10.0, -snr_db / 20.0);
  s.seed = seed;
  return sdofid::simulate_free_decay(s);
}

// A receptance table of 400 lines over 0.2-3 f_n, noise 10^(-SNR / 20) of the peak |H|.
sdofid::FrfRecord frf(double fn, double zeta, double snr_db, std::uint64_t seed) {
  sdofid::FrfSimulation s;
  s.natural_frequency_hz = fn;
  s.damping_ratio = zeta;
  s.min_frequency_hz = 0.2 * fn;
  s.max_frequency_hz = 3.0 * fn;
  s.lines = 400;
  s.noise_std = std::pow(10.0, -snr_db / 20.0) / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta));
  s.seed = seed;
  return sdofid::simulate_frf(s);
}

// A linear sweep 0.5-2 f_n at fs = 25 f_n, at the largest rate the sweep route assumes
// quasi-stationary: S_max = 54 f_n^2 zeta^2 Hz/min (ISO 7626-2, as Ewins 2000, "Modal Testing",
// section 3.9 quotes it), but with at most kMaxSweepSamples samples (zeta 0.02: 2 x S_max; none
// at zeta 0.002, which would take 10^7); output noise 10^(-SNR / 20) of the peak response.
constexpr double kMaxSweepSamples = 50000;
sdofid::TimeRecord sweep(double fn, double zeta, double snr_db, std::uint64_t seed) {
  sdofid::SweepSimulation s;
  s.natural_frequency_hz = fn;
  s.damping_ratio = zeta;
  s.start_frequency_hz = 0.5 * fn;
  s.end_frequency_hz = 2.0 * fn;
  const double rate_hz_per_s = 54.0 * fn * fn * zeta * zeta / 60.0;
  s.sample_rate_hz = 25.0 * fn;
  s.duration_s = std::min(1.5 * fn / rate_hz_per_s, kMaxSweepSamples / s.sample_rate_hz);
  s.output_noise_std = std::pow(10.0, -snr_db / 20.0) / (2.0 * zeta);
  s.seed = seed;
  return sdofid::simulate_sweep(s);
}

std::string share(std::size_t k, std::size_t n) { return sdofid_bench::wilson_share(k, n); }

std::string table(const std::string& route, const Counts& c) {
  std::vector<std::pair<std::string, std::size_t>> rows(c.reasons.begin(), c.reasons.end());
  std::stable_sort(rows.begin(), rows.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string out = "| " + route + ": any suspicion (status suspect) | " +
                    std::to_string(c.suspect) + " / " + std::to_string(c.records) + " | " +
                    share(c.suspect, c.records) + " |" +
                    (static_cast<double>(c.suspect) > kAlarmRate * static_cast<double>(c.records) ? " > 5 %" : "") +
                    " |\n";
  for (const auto& [reason, k] : rows) {
    const bool high = static_cast<double>(k) > kAlarmRate * static_cast<double>(c.records);
    out += "| " + route + ": " + reason + " | " + std::to_string(k) + " / " +
           std::to_string(c.records) + " | " + share(k, c.records) + " | " + (high ? "> 5 %" : "") +
           " |\n";
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t reps = 6;
  std::string markdown;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--reps") reps = std::strtoul(argv[i + 1], nullptr, 10);
    if (a == "--markdown") markdown = argv[i + 1];
  }
  Counts cd, cf, cs;
  std::uint64_t seed = 1;
  for (double fn : kFns)
    for (double zeta : kZetas)
      for (double snr : kSnrsDb) {
        for (std::size_t k = 0; k < reps; ++k, ++seed) {
          tally(sdofid::identify_free_decay(decay(fn, zeta, snr, seed), 0, {}), cd);
          tally(sdofid::identify_frf(frf(fn, zeta, snr, seed), {}), cf);
          if (zeta >= 0.01)
            tally(sdofid::identify_sweep(sweep(fn, zeta, snr, seed), 0, 1, false, {}), cs);
        }
        std::fprintf(stderr, "f_n %g zeta %g SNR %g dB\n", fn, zeta, snr);
      }
  std::string out = "| route: reason | records | rate (95 % CI) | |\n|---|---|---|---|\n";
  out += table("decay", cd) + table("FRF", cf) + table("sweep", cs);
  std::fputs(out.c_str(), stdout);
  if (!markdown.empty()) {
    if (FILE* f = std::fopen(markdown.c_str(), "w")) {
      std::fputs(out.c_str(), f);
      std::fclose(f);
    }
  }
  return 0;
}
