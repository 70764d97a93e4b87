// Monte Carlo of the routes of issue 21 ("How it is checked"): the impact route and the joint
// fit of several responses against the Cramer-Rao bound, and how often the FRF shape chosen by
// the information criterion is the true one.
//
//   bench_routes [--reps M] [--markdown FILE] [--threads T]
//
// 1. Impact (identify_impact after classify_record, defaults): a half-sine hammer pulse in a
//    force channel, the response a free decay from the pulse on (simulate_free_decay's
//    ImpactChannel), white noise on both. The bound is crlb_free_decay of the whole decay from
//    the release (decay_crlb_input); the route fits the decay after the pulse and its guard
//    and drops the first samples, so RMSE / CRLB slightly above 1 is the expected best.
// 2. Joint time fit (identify_responses after classify_record): three accelerometers of one
//    mode with amplitudes 1, 0.5, 0.25 and the same noise. The bound of the shared (f_n, zeta)
//    is [sum_i C_i^-1]^-1 with C_i the 2 x 2 block of channel i's CRLB (the channels' nuisance
//    parameters are their own, so their efficient Fisher informations add; THEORY.md section 7).
// 3. FRF shape by BIC (identify_frf_data, model unset): receptance, mobility and accelerance
//    records with a complex gain, at SNR 20, 30, 40 dB (20 log10(max |H| / sigma), sigma the
//    total noise std); the share of records whose chosen model is the true one.
// Each table row: M seeded records; bias and RMSE in bounds; coverage of estimate +- 1.96 std
// with its Wilson 95 % interval; the share where the route recommended its time fit (impact).
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "bench_util.hpp"
#include "sdofid/model/crlb.hpp"
#include "sdofid/model/simulate.hpp"
#include "sdofid/pipeline/api.hpp"
#include "sdofid/pipeline/classify.hpp"
#include "sdofid/pipeline/identify_multi.hpp"

namespace {

using sdofid_bench::cell;
using sdofid_bench::fmt;
constexpr auto share = sdofid_bench::wilson_share;  // k / n with its Wilson 95 % interval

constexpr double kZ95 = 1.959963984540054;  // two-sided 95 % normal quantile

// The records of rows 1 and 2: a 2 s record at 2 kHz of a 50 Hz mode with a 0.1 s pre-trigger;
// values as a small structure's hammer test (field_cases impact_pair: 20-400 Hz, 1-10 kHz).
constexpr double kFnHz = 50.0;
constexpr double kSampleRateHz = 2000.0;
constexpr std::size_t kSamples = 4000;
constexpr std::size_t kPretrigger = 200;

struct Truth {
  double fn_hz = kFnHz, zeta = 0.0, crlb_fn_hz = NAN, crlb_zeta = NAN;
};

// Errors of the identified records against the truth, and how many failed.
struct Tally {
  std::size_t n = 0, failed = 0, suspect = 0, in_fn = 0, in_zeta = 0, time_recommended = 0;
  double sum_fn = 0, sum_zeta = 0, sq_fn = 0, sq_zeta = 0;

  void add(const sdofid::Expected<sdofid::Identification>& id, const Truth& t) {
    ++n;
    if (!id) {
      ++failed;
      return;
    }
    suspect += id->status == sdofid::Status::kSuspect ? 1 : 0;
    const sdofid::Estimate& e = id->recommended;
    time_recommended += e.method.find("time") != std::string::npos ? 1 : 0;
    const double dfn = e.natural_frequency_hz - t.fn_hz, dz = e.damping_ratio - t.zeta;
    in_fn += std::abs(dfn) <= kZ95 * e.natural_frequency_hz_std ? 1 : 0;
    in_zeta += std::abs(dz) <= kZ95 * e.damping_ratio_std ? 1 : 0;
    sum_fn += dfn;
    sum_zeta += dz;
    sq_fn += dfn * dfn;
    sq_zeta += dz * dz;
  }
  [[nodiscard]] double ok() const { return static_cast<double>(n - failed); }
};

std::vector<std::string> error_cells(const Tally& s, const Truth& t) {
  const double m = s.ok();
  return {cell(s.sum_fn / m / t.crlb_fn_hz, "%+.2f"), cell(std::sqrt(s.sq_fn / m) / t.crlb_fn_hz, "%.2f"),
          share(s.in_fn, s.n - s.failed), cell(s.sum_zeta / m / t.crlb_zeta, "%+.2f"),
          cell(std::sqrt(s.sq_zeta / m) / t.crlb_zeta, "%.2f"), share(s.in_zeta, s.n - s.failed),
          fmt("%zu / %zu", s.failed, s.suspect)};
}

// Runs make_and_identify(k) for k < reps on `threads` threads into one tally.
template <typename Job>
Tally run(std::size_t reps, unsigned threads, const Truth& truth, Job job) {
  Tally tally;
  std::mutex m;
  sdofid_bench::parallel_for(
      reps, threads,
      [&](std::size_t k) {
        auto id = job(k);
        const std::lock_guard<std::mutex> lock(m);
        tally.add(id, truth);
      },
      [](std::size_t, std::size_t) {});
  return tally;
}

sdofid::DecaySimulation decay(double zeta, double snr_db, std::uint64_t seed) {
  sdofid::DecaySimulation s;
  s.natural_frequency_hz = kFnHz;
  s.damping_ratio = zeta;
  s.sample_rate_hz = kSampleRateHz;
  s.samples = kSamples;
  s.pretrigger_samples = kPretrigger;
  s.quantity = sdofid::Quantity::kAcceleration;
  s.noise_std = std::pow(10.0, -snr_db / 20.0);
  s.seed = seed;
  return s;
}

Truth decay_truth(const sdofid::DecaySimulation& s) {
  const auto b = sdofid::crlb_free_decay(sdofid::decay_crlb_input(s));
  return {kFnHz, s.damping_ratio, b.std_fn_hz, b.std_zeta};
}

// --- 1. The impact route.

sdofid::DecaySimulation impact_record(double zeta, double snr_db, std::uint64_t seed) {
  sdofid::DecaySimulation s = decay(zeta, snr_db, seed);
  sdofid::ImpactChannel hammer;
  hammer.name = "force_N";
  hammer.peak = 100.0;
  hammer.pulse_samples = 4;  // a 2 ms pulse: a steel tip on a small structure
  hammer.noise_std = 0.01;
  s.excitation = hammer;
  s.channel_name = "accel_ms2";
  return s;
}

sdofid::Expected<sdofid::Identification> identify_as_lab(const sdofid::TimeRecord& r) {
  const sdofid::RecordPlan plan = sdofid::classify_record(r);
  if (plan.kind == sdofid::RecordClass::kImpact) return sdofid::identify_impact(r, plan);
  if (plan.kind == sdofid::RecordClass::kMultiResponse) return sdofid::identify_responses(r, plan);
  return sdofid::make_error(sdofid::ErrorCode::kInternal,
                            "classified as " + std::string(sdofid::to_string(plan.kind)));
}

std::string impact_rows(std::size_t reps, unsigned threads) {
  sdofid_bench::MarkdownTable t({"zeta", "SNR dB", "bias f_n / CRLB", "RMSE f_n / CRLB",
                                 "f_n coverage", "bias zeta / CRLB", "RMSE zeta / CRLB",
                                 "zeta coverage", "failed / suspect", "time fit recommended"});
  for (const double zeta : {0.005, 0.02, 0.05}) {
    for (const double snr : {30.0, 50.0}) {
      const Truth truth = decay_truth(impact_record(zeta, snr, 1));
      const Tally s = run(reps, threads, truth, [&](std::size_t k) {
        return identify_as_lab(sdofid::simulate_free_decay(impact_record(zeta, snr, 100 + k)));
      });
      auto row = error_cells(s, truth);
      row.insert(row.begin(), {cell(zeta), cell(snr, "%.0f")});
      row.push_back(share(s.time_recommended, s.n - s.failed));
      t.add(std::move(row));
    }
  }
  return t.str();
}

// --- 2. The joint fit of several responses.

constexpr double kChannelAmplitudes[] = {1.0, 0.5, 0.25};

sdofid::TimeRecord joint_record(double zeta, double snr_db, std::uint64_t seed) {
  sdofid::TimeRecord all;
  for (std::size_t c = 0; c < std::size(kChannelAmplitudes); ++c) {
    sdofid::DecaySimulation s = decay(zeta, snr_db, seed * 7 + c);
    s.amplitude = kChannelAmplitudes[c];
    s.phase_rad = 0.4 * static_cast<double>(c);
    s.channel_name = "acc" + std::to_string(c + 1) + "_ms2";
    sdofid::TimeRecord r = sdofid::simulate_free_decay(s);
    if (c == 0) all = r;
    else all.channels.push_back(std::move(r.channels.front()));
  }
  return all;
}

// The bound of the shared (f_n, zeta): [sum_i C_i^-1]^-1 over the channels' 2 x 2 blocks.
Truth joint_truth(double zeta, double snr_db) {
  double a = 0, b = 0, c = 0;  // the summed information [[a, b], [b, c]]
  double best_fn = INFINITY;
  for (std::size_t k = 0; k < std::size(kChannelAmplitudes); ++k) {
    sdofid::DecaySimulation s = decay(zeta, snr_db, 1);
    s.amplitude = kChannelAmplitudes[k];
    s.phase_rad = 0.4 * static_cast<double>(k);
    const auto q = sdofid::crlb_free_decay(sdofid::decay_crlb_input(s));
    const double sf = q.std_fn_hz, sz = q.std_zeta, r = q.corr_fn_zeta;
    const double det = sf * sf * sz * sz * (1 - r * r);
    a += sz * sz / det;
    b += -r * sf * sz / det;
    c += sf * sf / det;
    best_fn = std::min(best_fn, sf);
  }
  const double det = a * c - b * b;
  std::fprintf(stderr, "joint bound / best single channel's, f_n: %.3f\n",
               std::sqrt(c / det) / best_fn);
  return {kFnHz, zeta, std::sqrt(c / det), std::sqrt(a / det)};
}

std::string joint_rows(std::size_t reps, unsigned threads) {
  sdofid_bench::MarkdownTable t({"zeta", "SNR dB", "bias f_n / CRLB", "RMSE f_n / CRLB",
                                 "f_n coverage", "bias zeta / CRLB", "RMSE zeta / CRLB",
                                 "zeta coverage", "failed / suspect"});
  for (const double zeta : {0.005, 0.02, 0.05}) {
    for (const double snr : {20.0, 40.0}) {
      const Truth truth = joint_truth(zeta, snr);
      const Tally s = run(reps, threads, truth, [&](std::size_t k) {
        return identify_as_lab(joint_record(zeta, snr, 300 + k));
      });
      auto row = error_cells(s, truth);
      row.insert(row.begin(), {cell(zeta), cell(snr, "%.0f")});
      t.add(std::move(row));
    }
  }
  return t.str();
}

// --- 3. The FRF shape chosen by the information criterion.

constexpr sdofid::FrfModel kShapes[] = {sdofid::FrfModel::kReceptance, sdofid::FrfModel::kMobility,
                                        sdofid::FrfModel::kAccelerance};

sdofid::FrfRecord shape_record(sdofid::FrfModel model, double zeta, double snr_db,
                               std::uint64_t seed) {
  sdofid::FrfSimulation s;
  s.natural_frequency_hz = kFnHz;
  s.damping_ratio = zeta;
  s.model = model;
  s.gain = std::polar(1.0, 0.3);
  s.min_frequency_hz = 0.5 * kFnHz;
  s.max_frequency_hz = 1.5 * kFnHz;
  s.lines = 201;
  const sdofid::FrfRecord clean = sdofid::simulate_frf(s);
  double peak = 0;
  for (const auto& h : clean.response) peak = std::max(peak, std::abs(h));
  s.noise_std = peak * std::pow(10.0, -snr_db / 20.0);
  s.seed = seed;
  return sdofid::simulate_frf(s);
}

std::string shape_rows(std::size_t reps, unsigned threads) {
  sdofid_bench::MarkdownTable t({"true shape", "zeta", "SNR dB", "chosen = true",
                                 "f_n coverage", "zeta coverage", "failed / suspect"});
  for (const auto model : kShapes) {
    for (const double zeta : {0.01, 0.05}) {
      for (const double snr : {20.0, 30.0, 40.0}) {
        std::size_t right = 0;
        std::mutex m;
        const Tally s = run(reps, threads, {kFnHz, zeta, NAN, NAN}, [&](std::size_t k) {
          const auto r = shape_record(model, zeta, snr, 700 + k);
          auto id = sdofid::identify_frf_data(r.frequency_hz, r.response);
          const std::lock_guard<std::mutex> lock(m);
          right += id && id->model == sdofid::to_string(model) ? 1 : 0;
          return id;
        });
        t.add({std::string(sdofid::to_string(model)), cell(zeta), cell(snr, "%.0f"),
               share(right, s.n), share(s.in_fn, s.n - s.failed), share(s.in_zeta, s.n - s.failed),
               fmt("%zu / %zu", s.failed, s.suspect)});
      }
    }
  }
  return t.str();
}

}  // namespace

int main(int argc, char** argv) {
  const sdofid_bench::BenchArgs args(argc, argv);
  const std::size_t reps = args.count("--reps", 200);
  const auto threads = static_cast<unsigned>(
      args.count("--threads", std::max(1u, std::thread::hardware_concurrency())));
  const std::string markdown = args.text("--markdown");
  const std::string out = fmt("%zu records per row\n\n", reps) +
                          "### Impact route against the CRLB\n\n" + impact_rows(reps, threads) +
                          "\n### Joint fit of three responses against the joint CRLB\n\n" +
                          joint_rows(reps, threads) + "\n### FRF shape chosen by BIC\n\n" +
                          shape_rows(reps, threads);
  std::fputs(out.c_str(), stdout);
  if (!markdown.empty() && !sdofid_bench::write_file(markdown, out)) return 1;
  return 0;
}
