// False-alarm rate of every suspicion and warning under its null (issue 22 item 6): clean,
// seeded, single-mode records of each route (free decay, FRF table, swept sine, impact test,
// ambient record), over a grid of f_n, zeta and SNR, identified with the defaults as a user's
// record would be (identify_free_decay; identify_frf with the shape not given; identify_sweep
// in the time domain; identify_impact after classify_record; identify_ambient). The noise is
// white, and for the decays also AR(1) with phi 0.5 and 0.9 (coloured sensor noise, the same
// variance). Counted per record: each Suspicion in Identification::suspicions, each warning
// (its text with the numbers replaced by '#', the first kTemplateChars characters: one template
// per rule), and each refusal (the error's text, likewise). A reason firing on more than 5 % of
// these records is a bug to fix or a threshold to justify.
//
//   bench_false_alarms [--reps M] [--markdown FILE]
//
// M records per grid point (default 6): 3 f_n x 3 zeta x 3 SNR x M per route (the sweeps: the
// two larger zeta only; the ambient records: 2 f_n x 2 zeta x 2 noise levels x M).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "pipeline/impact_sim.hpp"
#include "sdofid/model/simulate.hpp"
#include "sdofid/pipeline/ambient.hpp"
#include "sdofid/pipeline/classify.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/pipeline/identify_multi.hpp"
#include "sdofid/pipeline/qualify.hpp"

namespace {

constexpr double kZ95 = 1.959963984540054;
constexpr std::size_t kTemplateChars = 90;  // enough to tell the rules apart, short for a table
constexpr double kAlarmRate = 0.05;         // the issue's line: above it, a bug or a justification
constexpr double kFns[] = {2.0, 40.0, 900.0};       // Hz
constexpr double kZetas[] = {0.002, 0.02, 0.1};
constexpr double kSnrsDb[] = {20.0, 40.0, 60.0};    // peak amplitude over noise std
constexpr double kImpactFns[] = {20.0, 100.0, 400.0};  // Hz, at fs 2048 Hz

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

// The same decay with AR(1) noise e_k = phi e_(k-1) + u_k of the same (stationary) std,
// started in its stationary state.
sdofid::TimeRecord decay_ar1(double fn, double zeta, double snr_db, double phi, std::uint64_t seed) {
  sdofid::TimeRecord r = decay(fn, zeta, std::numeric_limits<double>::infinity(), seed);  // no noise
  const double sigma = std::pow(10.0, -snr_db / 20.0);
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::normal_distribution<double> g(0.0, 1.0);
  double e = sigma * g(rng);
  for (double& v : r.channels[0].values) {
    v += e;
    e = phi * e + sigma * std::sqrt(1.0 - phi * phi) * g(rng);
  }
  return r;
}

// A hammer test (tests/pipeline/impact_sim.hpp: half-sine pulse of 1 ms, acceleration, force
// noise 0.05 N on a 100 N pulse) at fs = 2048 Hz, 4096 samples; response noise 10^(-SNR / 20)
// of the free decay's initial envelope. Identified as a user's file: classify, then the route.
sdofid::Expected<sdofid::Identification> impact(double fn, double zeta, double snr_db, std::uint64_t seed) {
  sdofid::testing::ImpactTest s;
  s.fn = fn;
  s.zeta = zeta;
  s.seed = seed;
  s.response_noise = std::pow(10.0, -snr_db / 20.0) * sdofid::testing::impact_envelope(s);
  const sdofid::TimeRecord rec = sdofid::testing::simulate_impact(s);
  return sdofid::identify_impact(rec, sdofid::classify_record(rec));
}

// An ambient record of one mode at fs = 20 f_n over 400 correlation times 1 / (zeta w_n) (at
// most 200000 samples), measurement noise `noise_relative` of the response rms.
sdofid::Expected<sdofid::Identification> ambient(double fn, double zeta, double noise_relative,
                                                 std::uint64_t seed) {
  sdofid::AmbientSimulation s;
  s.modes = {sdofid::AmbientMode{fn, zeta, {1.0}}};
  s.sample_rate_hz = 20.0 * fn;
  s.samples = static_cast<std::size_t>(std::min(200000.0, 400.0 / (zeta * 2.0 * M_PI * fn) * s.sample_rate_hz));
  s.noise_relative = noise_relative;
  s.seed = seed;
  const std::size_t channel[] = {0};
  return sdofid::identify_ambient(sdofid::simulate_ambient(s), channel);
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
  Counts cd, cd5, cd9, cf, cs, ci, ca;
  std::uint64_t seed = 1;
  for (double fn : kFns)
    for (double zeta : kZetas)
      for (double snr : kSnrsDb) {
        for (std::size_t k = 0; k < reps; ++k, ++seed) {
          tally(sdofid::identify_free_decay(decay(fn, zeta, snr, seed), 0, {}), cd);
          tally(sdofid::identify_free_decay(decay_ar1(fn, zeta, snr, 0.5, seed), 0, {}), cd5);
          tally(sdofid::identify_free_decay(decay_ar1(fn, zeta, snr, 0.9, seed), 0, {}), cd9);
          tally(sdofid::identify_frf(frf(fn, zeta, snr, seed), {}), cf);
          if (zeta >= 0.01)
            tally(sdofid::identify_sweep(sweep(fn, zeta, snr, seed), 0, 1, false, {}), cs);
        }
        std::fprintf(stderr, "f_n %g zeta %g SNR %g dB\n", fn, zeta, snr);
      }
  // Impact tests: f_n 20-400 Hz as field_cases impact_pair (fs 2048 Hz).
  for (double fn : kImpactFns)
    for (double zeta : kZetas)
      for (double snr : kSnrsDb)
        for (std::size_t k = 0; k < reps; ++k, ++seed) tally(impact(fn, zeta, snr, seed), ci);
  std::fprintf(stderr, "impact done\n");
  for (double fn : {2.0, 40.0})
    for (double zeta : {0.01, 0.05})
      for (double noise : {0.01, 0.1})
        for (std::size_t k = 0; k < reps; ++k, ++seed) tally(ambient(fn, zeta, noise, seed), ca);
  std::string out = "| route: reason | records | rate (95 % CI) | |\n|---|---|---|---|\n";
  out += table("decay", cd) + table("decay AR(1) 0.5", cd5) + table("decay AR(1) 0.9", cd9) +
         table("FRF", cf) + table("sweep", cs) + table("impact", ci) + table("ambient", ca);
  std::fputs(out.c_str(), stdout);
  if (!markdown.empty()) {
    if (FILE* f = std::fopen(markdown.c_str(), "w")) {
      std::fputs(out.c_str(), f);
      std::fclose(f);
    }
  }
  return 0;
}
