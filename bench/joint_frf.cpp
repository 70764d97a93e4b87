// The global (joint) fit of several FRFs against the Cramer-Rao bound (issue 21, item 5):
// tables of three receptance FRFs of one pole, each with its own residue and noise level
// (simulate_frf, seeded), identified by identify_frfs with the shape given (receptance, as the
// bound assumes). Per configuration, M records: the bias of f_n and zeta (in bounds), the RMSE
// over the bound, the share of records whose truth lies in estimate +- 1.96 std (with its Wilson
// 95 % interval), and the median joint std over the best single FRF's.
//
//   bench_joint_frf [--reps M] [--markdown FILE]
//
// The bound of the joint fit: each FRF's own gain is its own nuisance, so the information on
// (f_n, zeta) is the sum over FRFs of each FRF's marginal information C_c^-1 (crlb_frf's 2 x 2
// covariance of f_n and zeta, complex gain unknown: THEORY.md section 7), and the bound is the
// inverse of that sum.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "sdofid/model/crlb.hpp"
#include "sdofid/model/simulate.hpp"
#include "sdofid/pipeline/identify_multi.hpp"

namespace {

constexpr double kZ95 = 1.959963984540054;
constexpr double kFn = 50.0;  // Hz, every record

struct Config {
  double zeta, snr_db;
};

// The FRFs of one record: residues 1, -0.6, 0.3 (peak |H| = |G| / (2 zeta)), noise std (total)
// the largest peak over 10^(snr / 20), the same on every FRF (so the SNRs differ by residue);
// 400 lines over 0.5-1.5 f_n.
std::vector<sdofid::FrfSimulation> tables(const Config& c, std::uint64_t seed) {
  std::vector<sdofid::FrfSimulation> out;
  const double noise = 1.0 / (2.0 * c.zeta) / std::pow(10.0, c.snr_db / 20.0);
  const std::complex<double> gains[] = {1.0, -0.6, 0.3};
  for (std::size_t k = 0; k < 3; ++k) {
    sdofid::FrfSimulation s;
    s.natural_frequency_hz = kFn;
    s.damping_ratio = c.zeta;
    s.gain = gains[k];
    s.min_frequency_hz = 0.5 * kFn;
    s.max_frequency_hz = 1.5 * kFn;
    s.lines = 400;
    s.noise_std = noise;
    s.seed = seed * 10 + k;
    s.name = "H" + std::to_string(k + 1);
    out.push_back(s);
  }
  return out;
}

// The joint bound: (sum_c C_c^-1)^-1 of the FRFs' own 2 x 2 bounds.
std::pair<double, double> joint_bound(const std::vector<sdofid::FrfSimulation>& sims) {
  double i11 = 0, i12 = 0, i22 = 0;
  for (const auto& s : sims) {
    sdofid::FrfCrlbInput in = sdofid::frf_crlb_input(s);
    in.gain_treatment = sdofid::FrfGain::kUnknownComplex;
    const sdofid::CrlbResult b = sdofid::crlb_frf(in);
    const double c11 = b.std_fn_hz * b.std_fn_hz, c22 = b.std_zeta * b.std_zeta;
    const double c12 = b.corr_fn_zeta * b.std_fn_hz * b.std_zeta;
    const double det = c11 * c22 - c12 * c12;
    i11 += c22 / det, i22 += c11 / det, i12 -= c12 / det;
  }
  const double det = i11 * i22 - i12 * i12;
  return {std::sqrt(i22 / det), std::sqrt(i11 / det)};
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Wilson score interval of a share k / n at 95 %.
std::string share(std::size_t k, std::size_t n) {
  if (n == 0) return "-";
  const double p = static_cast<double>(k) / static_cast<double>(n), z = kZ95;
  const double d = 1 + z * z / static_cast<double>(n);
  const double c = (p + z * z / (2.0 * static_cast<double>(n))) / d;
  const double h = z * std::sqrt(p * (1 - p) / static_cast<double>(n) +
                                 z * z / (4.0 * static_cast<double>(n * n))) / d;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f %% (%.1f-%.1f)", 100 * p, 100 * (c - h), 100 * (c + h));
  return buf;
}

struct Tally {
  std::size_t n = 0, failed = 0, joint = 0, in_fn = 0, in_z = 0, suspect = 0;
  double sum_fn = 0, sum_z = 0, ss_fn = 0, ss_z = 0;
  std::vector<double> gain_fn, gain_z;  // joint std over the best single FRF's
};

std::string run(const Config& c, std::size_t reps) {
  Tally t;
  sdofid::IdentifyOptions o;
  o.model = sdofid::FrfModel::kReceptance;
  const auto bound = joint_bound(tables(c, 1));
  for (std::size_t r = 0; r < reps; ++r) {
    std::vector<sdofid::FrfRecord> frfs;
    for (const auto& s : tables(c, 1000 + r)) frfs.push_back(sdofid::simulate_frf(s));
    ++t.n;
    const auto id = sdofid::identify_frfs(frfs, o);
    if (!id) {
      ++t.failed;
      continue;
    }
    const sdofid::Estimate& e = id->recommended;
    t.joint += e.method == "joint_frf_fit" ? 1 : 0;
    t.suspect += id->status == sdofid::Status::kSuspect ? 1 : 0;
    const double df = e.natural_frequency_hz - kFn, dz = e.damping_ratio - c.zeta;
    t.sum_fn += df, t.sum_z += dz, t.ss_fn += df * df, t.ss_z += dz * dz;
    t.in_fn += std::abs(df) <= kZ95 * e.natural_frequency_hz_std ? 1 : 0;
    t.in_z += std::abs(dz) <= kZ95 * e.damping_ratio_std ? 1 : 0;
    double best_fn = INFINITY, best_z = INFINITY;
    for (const auto& ch : id->channels) {
      best_fn = std::min(best_fn, ch.estimate.natural_frequency_hz_std);
      best_z = std::min(best_z, ch.estimate.damping_ratio_std);
    }
    t.gain_fn.push_back(e.natural_frequency_hz_std / best_fn);
    t.gain_z.push_back(e.damping_ratio_std / best_z);
  }
  const double ok = static_cast<double>(t.n - t.failed);
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "| zeta %.3g, %.0f dB | %zu/%zu | %zu | %+.2f | %+.2f | %.2f | %.2f | %s | %s | %.2f | %.2f |",
                c.zeta, c.snr_db, t.joint, t.n, t.suspect, t.sum_fn / ok / bound.first,
                t.sum_z / ok / bound.second, std::sqrt(t.ss_fn / ok) / bound.first,
                std::sqrt(t.ss_z / ok) / bound.second, share(t.in_fn, t.n - t.failed).c_str(),
                share(t.in_z, t.n - t.failed).c_str(), median(t.gain_fn), median(t.gain_z));
  return buf;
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
      "| configuration | joint fits | suspect | bias f_n / CRLB | bias zeta / CRLB | RMSE / CRLB, "
      "f_n | zeta | f_n coverage (95 % CI) | zeta coverage (95 % CI) | joint std / best FRF's, "
      "f_n | zeta |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Config c : {Config{0.005, 30}, Config{0.005, 40}, Config{0.02, 30}, Config{0.02, 40}}) {
    out += run(c, reps) + "\n";
    std::fprintf(stderr, "zeta %g, %g dB\n", c.zeta, c.snr_db);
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
