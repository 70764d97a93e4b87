// The global (joint) fit of several FRFs against the Cramer-Rao bound (issue 21, item 5):
// tables of three receptance FRFs of one pole, each with its own real residue (1, -0.6, 0.3),
// the same noise on each (so their SNRs differ by the residue), identified by identify_frfs
// with the shape given (receptance, as the bound assumes). Per configuration, M records: the
// bias of f_n and zeta (in bounds), the RMSE over the bound, the share of records whose truth
// lies in estimate +- 1.96 std (with its Wilson 95 % interval), and the median joint std over the
// best single FRF's.
//
//   bench_joint_frf [--reps M] [--markdown FILE]
//
// The bound of the joint fit: each FRF's gain is its own nuisance, so the information on
// (f_n, zeta) is the sum over the FRFs of each FRF's marginal information C_c^-1 (crlb_frf's
// 2 x 2 covariance of f_n and zeta, THEORY.md section 7), and the bound is the inverse of that
// sum. The gain is unknown and real (FrfGain::kUnknownReal): the joint fit takes a real gain per
// FRF when the FRF's own fit found its phase at 0 or 180 degrees, as it does on these records.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "sdofid/model/crlb.hpp"
#include "sdofid/model/simulate.hpp"
#include "sdofid/pipeline/identify_multi.hpp"

namespace {

using sdofid_bench::cell;
using sdofid_bench::fmt;
using sdofid_bench::wilson_share;

constexpr double kZ95 = 1.959963984540054;  // the normal distribution's 97.5 % quantile
constexpr double kFn = 50.0;                // Hz, every record
constexpr std::size_t kLines = 400;         // over 0.5-1.5 f_n: a stepped-sine table's density

struct Config {
  double zeta, snr_db;
};

// The FRFs of one record: noise std (total) the largest peak |G| / (2 zeta) over 10^(snr / 20).
std::vector<sdofid::FrfSimulation> tables(const Config& c, std::uint64_t seed) {
  std::vector<sdofid::FrfSimulation> out;
  const double noise = 1.0 / (2.0 * c.zeta) / std::pow(10.0, c.snr_db / 20.0);
  const double gains[] = {1.0, -0.6, 0.3};
  for (std::size_t k = 0; k < 3; ++k) {
    sdofid::FrfSimulation s;
    s.natural_frequency_hz = kFn;
    s.damping_ratio = c.zeta;
    s.gain = gains[k];
    s.min_frequency_hz = 0.5 * kFn;
    s.max_frequency_hz = 1.5 * kFn;
    s.lines = kLines;
    s.noise_std = noise;
    s.seed = seed * 10 + k;
    s.name = "H" + std::to_string(k + 1);
    out.push_back(s);
  }
  return out;
}

// The joint bound (std f_n, std zeta): (sum_c C_c^-1)^-1 of the FRFs' own 2 x 2 bounds.
std::pair<double, double> joint_bound(const std::vector<sdofid::FrfSimulation>& sims) {
  double i11 = 0, i12 = 0, i22 = 0;
  for (const auto& s : sims) {
    sdofid::FrfCrlbInput in = sdofid::frf_crlb_input(s);
    in.gain_treatment = sdofid::FrfGain::kUnknownReal;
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
  if (v.empty()) return sdofid_bench::kNaN;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct Tally {
  std::size_t n = 0, failed = 0, joint = 0, in_fn = 0, in_z = 0, suspect = 0;
  double sum_fn = 0, sum_z = 0, ss_fn = 0, ss_z = 0;
  std::vector<double> gain_fn, gain_z;  // joint std over the best single FRF's
};

void add(Tally& t, const sdofid::Identification& id, const Config& c) {
  const sdofid::Estimate& e = id.recommended;
  t.joint += e.method == "joint_frf_fit" ? 1 : 0;
  t.suspect += id.status == sdofid::Status::kSuspect ? 1 : 0;
  const double df = e.natural_frequency_hz - kFn, dz = e.damping_ratio - c.zeta;
  t.sum_fn += df, t.sum_z += dz, t.ss_fn += df * df, t.ss_z += dz * dz;
  t.in_fn += std::abs(df) <= kZ95 * e.natural_frequency_hz_std ? 1 : 0;
  t.in_z += std::abs(dz) <= kZ95 * e.damping_ratio_std ? 1 : 0;
  double best_fn = INFINITY, best_z = INFINITY;
  for (const auto& ch : id.channels) {
    best_fn = std::min(best_fn, ch.estimate.natural_frequency_hz_std);
    best_z = std::min(best_z, ch.estimate.damping_ratio_std);
  }
  t.gain_fn.push_back(e.natural_frequency_hz_std / best_fn);
  t.gain_z.push_back(e.damping_ratio_std / best_z);
}

std::vector<std::string> run(const Config& c, std::size_t reps) {
  Tally t;
  sdofid::IdentifyOptions o;
  o.model = sdofid::FrfModel::kReceptance;
  const auto bound = joint_bound(tables(c, 1));
  for (std::size_t r = 0; r < reps; ++r) {
    std::vector<sdofid::FrfRecord> frfs;
    for (const auto& s : tables(c, 1000 + r)) frfs.push_back(sdofid::simulate_frf(s));
    ++t.n;
    const auto id = sdofid::identify_frfs(frfs, o);
    if (id) add(t, *id, c);
    else ++t.failed;
  }
  const std::size_t ok_n = t.n - t.failed;
  const double ok = static_cast<double>(ok_n);
  return {fmt("zeta %.3g, %.0f dB", c.zeta, c.snr_db), fmt("%zu/%zu", t.joint, t.n),
          fmt("%zu", t.suspect), cell(t.sum_fn / ok / bound.first, "%+.2f"),
          cell(t.sum_z / ok / bound.second, "%+.2f"),
          cell(std::sqrt(t.ss_fn / ok) / bound.first, "%.2f"),
          cell(std::sqrt(t.ss_z / ok) / bound.second, "%.2f"), wilson_share(t.in_fn, ok_n),
          wilson_share(t.in_z, ok_n), cell(median(t.gain_fn), "%.2f"),
          cell(median(t.gain_z), "%.2f")};
}

}  // namespace

int main(int argc, char** argv) {
  const sdofid_bench::BenchArgs args(argc, argv);
  const std::size_t reps = args.count("--reps", 200);
  const std::string markdown = args.text("--markdown");
  sdofid_bench::MarkdownTable table(
      {"configuration", "joint fits", "suspect", "bias f_n / CRLB", "bias zeta / CRLB",
       "RMSE / CRLB, f_n", "RMSE / CRLB, zeta", "f_n coverage (95 % CI)",
       "zeta coverage (95 % CI)", "joint std / best FRF's, f_n", "joint std / best FRF's, zeta"});
  for (const Config c : {Config{0.005, 30}, Config{0.005, 40}, Config{0.02, 30}, Config{0.02, 40}}) {
    table.add(run(c, reps));
    std::fprintf(stderr, "zeta %g, %g dB done\n", c.zeta, c.snr_db);
  }
  const std::string out = table.str();
  std::fputs(out.c_str(), stdout);
  return markdown.empty() || sdofid_bench::write_file(markdown, out) ? 0 : 1;
}
