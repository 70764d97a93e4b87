// Coverage of the reported 95 % intervals under real noise (issue 22 item 2): free decays with
// AR(1) noise (phi 0, 0.5, 0.9, 0.95; the noise's variance the same in every run) and FRFs
// with multiplicative noise (H (1 + eps), eps complex Gaussian, E|eps|^2 = p^2, p 2 % and 5 %).
// For each configuration, M seeded records: the share whose truth lies in estimate +- 1.96 std
// for f_n and for zeta, with its Wilson 95 % interval, and the RMSE over the median std
// (near 1: the std is the scatter).
//
//   bench_coverage [--reps M] [--markdown FILE]
//
// The records are made here (simulate_free_decay / simulate_frf without noise, the noise added
// by a seeded generator), identified by the library's routes with defaults (identify_free_decay;
// identify_frf with the shape given, receptance).
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "sdofid/model/simulate.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace {

constexpr double kZ95 = 1.959963984540054;
constexpr double kFn = 10.0;  // Hz, every record

struct Tally {
  std::size_t n = 0, failed = 0, in_fn = 0, in_zeta = 0;
  std::vector<double> err_fn, err_zeta, std_fn, std_zeta;

  void add(const sdofid::Expected<sdofid::Identification>& id, double zeta) {
    ++n;
    if (!id) {
      ++failed;
      return;
    }
    const sdofid::Estimate& e = id->recommended;
    const double dfn = e.natural_frequency_hz - kFn, dz = e.damping_ratio - zeta;
    in_fn += std::abs(dfn) <= kZ95 * e.natural_frequency_hz_std ? 1 : 0;
    in_zeta += std::abs(dz) <= kZ95 * e.damping_ratio_std ? 1 : 0;
    err_fn.push_back(dfn);
    err_zeta.push_back(dz);
    std_fn.push_back(e.natural_frequency_hz_std);
    std_zeta.push_back(e.damping_ratio_std);
  }
};

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return v.empty() ? NAN : std::sqrt(s / static_cast<double>(v.size()));
}

std::string share(std::size_t k, std::size_t n) { return sdofid_bench::wilson_share(k, n); }

std::string row(const std::string& config, const Tally& t) {
  const std::size_t ok = t.n - t.failed;
  char buf[128];
  std::snprintf(buf, sizeof buf, " | %zu | %zu | %.2f | %.2f |", ok, t.failed,
                rms(t.err_fn) / median(t.std_fn), rms(t.err_zeta) / median(t.std_zeta));
  return "| " + config + " | " + share(t.in_fn, ok) + " | " + share(t.in_zeta, ok) + buf;
}

// A decay of kFn Hz at fs = 20 kFn over about 4 time constants, 40 dB (amplitude 1, noise std
// 0.01), the noise AR(1) with coefficient phi and that variance.
sdofid::TimeRecord coloured_decay(double zeta, double phi, std::uint64_t seed) {
  sdofid::DecaySimulation s;
  s.natural_frequency_hz = kFn;
  s.damping_ratio = zeta;
  s.sample_rate_hz = 20 * kFn;
  s.samples = static_cast<std::size_t>(4.0 / (zeta * 2 * M_PI * kFn) * s.sample_rate_hz);
  s.phase_rad = 0.3;
  s.seed = seed;
  sdofid::TimeRecord r = sdofid::simulate_free_decay(s);
  std::mt19937_64 rng(seed * 7919 + 13);
  std::normal_distribution<double> w(0.0, 0.01 * std::sqrt(1 - phi * phi));
  double e = std::normal_distribution<double>(0.0, 0.01)(rng);
  for (double& x : r.channels.front().values) {
    x += e;
    e = phi * e + w(rng);
  }
  return r;
}

// A receptance FRF of kFn Hz, 200 lines over 0.1-2 kFn, times (1 + eps); p = 0: white
// additive noise instead, each component's std 0.2 % of the peak |H| (the control).
sdofid::FrfRecord multiplicative_frf(double zeta, double p, std::uint64_t seed) {
  sdofid::FrfSimulation s;
  s.natural_frequency_hz = kFn;
  s.damping_ratio = zeta;
  s.min_frequency_hz = 0.1 * kFn;
  s.max_frequency_hz = 2 * kFn;
  s.lines = 200;
  s.seed = seed;
  sdofid::FrfRecord r = sdofid::simulate_frf(s);
  std::mt19937_64 rng(seed * 104729 + 7);
  if (p == 0.0) {
    double peak = 0;
    for (const auto& h : r.response) peak = std::max(peak, std::abs(h));
    std::normal_distribution<double> a(0.0, 2e-3 * peak);
    for (auto& h : r.response) h += std::complex<double>(a(rng), a(rng));
    return r;
  }
  std::normal_distribution<double> n(0.0, p / std::sqrt(2.0));
  for (auto& h : r.response) h *= std::complex<double>(1.0 + n(rng), n(rng));
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t reps = 200;
  std::string markdown;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--reps") reps = std::strtoul(argv[i + 1], nullptr, 10);
    if (a == "--markdown") markdown = argv[i + 1];
  }
  std::string out =
      "| configuration | f_n coverage (95 % CI) | zeta coverage (95 % CI) | identified | failed "
      "| RMSE / median std, f_n | zeta |\n|---|---|---|---|---|---|---|\n";
  for (const double zeta : {0.005, 0.02}) {
    for (const double phi : {0.0, 0.5, 0.9, 0.95}) {
      Tally t;
      for (std::size_t k = 0; k < reps; ++k)
        t.add(sdofid::identify_free_decay(coloured_decay(zeta, phi, 1000 + k), 0, {}), zeta);
      char c[96];
      std::snprintf(c, sizeof c, "decay zeta %.3g, AR(1) phi %.2g", zeta, phi);
      out += row(c, t) + "\n";
      std::fprintf(stderr, "%s\n", c);
    }
  }
  for (const double zeta : {0.005, 0.02}) {
    for (const double p : {0.0, 0.02, 0.05}) {
      Tally t;
      sdofid::IdentifyOptions o;
      o.model = sdofid::FrfModel::kReceptance;
      for (std::size_t k = 0; k < reps; ++k)
        t.add(sdofid::identify_frf(multiplicative_frf(zeta, p, 5000 + k), o), zeta);
      char c[96];
      if (p == 0.0)
        std::snprintf(c, sizeof c, "FRF zeta %.3g, white additive (control)", zeta);
      else
        std::snprintf(c, sizeof c, "FRF zeta %.3g, multiplicative %.3g %%", zeta, 100 * p);
      out += row(c, t) + "\n";
      std::fprintf(stderr, "%s\n", c);
    }
  }
  std::fputs(out.c_str(), stdout);
  if (!markdown.empty()) {
    if (FILE* f = std::fopen(markdown.c_str(), "w")) {
      std::fputs(out.c_str(), f);
      std::fclose(f);
    }
  }
  return 0;
}
