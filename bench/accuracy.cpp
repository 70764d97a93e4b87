// Accuracy benchmark: Monte Carlo over seeded synthetic records against the Cramer-Rao bound
// (THEORY.md section 7). For every estimator that identify_free_decay / identify_frf /
// identify_sweep reports: bias and RMSE of f_n and zeta, R = RMSE / CRLB, the outlier rate and
// the coverage of the reported 95 % interval (estimate +- 1.96 std).
//
//   bench_accuracy [--quick] [--full-grid] [--reps M] [--threads T] [--only decay,frf,sweep]
//                  [--markdown FILE] [--csv FILE] [--svg-dir DIR] [--seed S] [--check]
//
// The bounds are the library's own (crlb_free_decay, crlb_frf) for the same nuisance parameters
// and noise as the simulated record; tests/crlb_test.cpp cross-checks them against the reference
// implementation ../shared/crlb.py. Sweeps have no library bound: the bound here is the Fisher
// information of the noiseless simulated output with respect to (f_n, zeta, gain, offset and the
// two initial-state amplitudes), by central differences of simulate_sweep.
#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "bench_util.hpp"
#include "sdofid/model/crlb.hpp"
#include "sdofid/fit/decay_fit.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/model/oscillator.hpp"
#include "sdofid/model/simulate.hpp"

namespace {

using namespace sdofid_bench;
using sdofid::FrfModel;
using sdofid::Quantity;

constexpr double kFn = 10.0;            // natural frequency of every record, Hz
constexpr double kOutlierCrlbs = 10.0;  // |error| beyond this many bounds: an outlier
constexpr double kZ95 = 1.959963984540054;
// Decays: the maximum-likelihood fit of the bound's own model (one mode, offset, no drift) to
// the whole record, started at the truth. No estimator can know the truth: this one shows what
// the likelihood itself allows, where the bound is not attained (the threshold region).
constexpr const char* kReference = "mle_from_truth";

enum class Domain { kDecay, kFrf, kSweep };

const char* domain_name(Domain d) {
  switch (d) {
    case Domain::kDecay:
      return "decay";
    case Domain::kFrf:
      return "frf";
    case Domain::kSweep:
      return "sweep";
  }
  return "?";
}

const char* quantity_name(Quantity q) {
  switch (q) {
    case Quantity::kDisplacement:
      return "disp";
    case Quantity::kVelocity:
      return "vel";
    case Quantity::kAcceleration:
      return "accel";
  }
  return "?";
}

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// One grid point: the truth, the simulation (seed set per realisation) and its bound.
struct Point {
  Domain domain = Domain::kDecay;
  std::size_t id = 0;  // stable index within the domain (seeds do not depend on --only)
  double zeta = 0.0, snr_db = 0.0;
  // decays
  double fs_ratio = 0.0;
  Quantity quantity = Quantity::kDisplacement;
  sdofid::DecaySimulation decay;
  // FRF tables
  FrfModel model = FrfModel::kReceptance;
  sdofid::FrfSimulation frf;
  // sweeps
  sdofid::SweepSimulation sweep;
  std::size_t samples = 0;  // samples or lines
  sdofid::CrlbResult crlb;
  // FRF tables: the bound with one unknown real gain (crlb is the complex-gain one until the runs
  // show that frf_fit fitted a real gain, see choose_frf_bound).
  sdofid::CrlbResult crlb_real_gain;
  std::string bound;  // which bound crlb is, for the tables
};

// ---------------------------------------------------------------------------------------------
// Grids.

// Decay record length: 5 time constants of the slowest exponential (8 when over-damped), at most
// 200 cycles (the lightest damping then rings through the record, to 28 % at zeta = 0.001).
double decay_duration_s(double zeta) {
  const double wn = sdofid::kTwoPi * kFn;
  if (zeta < 1.0) return std::min(5.0 / (zeta * wn), 200.0 / kFn);
  return 8.0 / (wn * (zeta - std::sqrt(zeta * zeta - 1.0)));
}

// Thinned (default): velocity and acceleration at fs = 20 f_n only; --full-grid: every combination.
std::vector<Point> decay_grid(bool quick, bool full) {
  const std::vector<double> zetas = quick ? std::vector<double>{0.001, 0.05, 1.5}
                                          : std::vector<double>{0.001, 0.01, 0.05, 0.2, 1.5};
  const std::vector<double> snrs =
      quick ? std::vector<double>{20} : std::vector<double>{10, 20, 40};
  const std::vector<double> ratios = quick ? std::vector<double>{20} : std::vector<double>{20, 100};
  const std::vector<Quantity> qs =
      quick ? std::vector<Quantity>{Quantity::kDisplacement, Quantity::kVelocity}
            : std::vector<Quantity>{Quantity::kDisplacement, Quantity::kVelocity,
                                    Quantity::kAcceleration};
  std::vector<Point> out;
  std::size_t id = 0;
  for (double ratio : ratios) {
    for (Quantity q : qs) {
      if (!full && ratio != 20 && q != Quantity::kDisplacement) continue;
      for (double z : zetas) {
        for (double snr : snrs) {
          Point p;
          p.domain = Domain::kDecay;
          p.id = id++;
          p.zeta = z;
          p.snr_db = snr;
          p.fs_ratio = ratio;
          p.quantity = q;
          auto& s = p.decay;
          s.natural_frequency_hz = kFn;
          s.damping_ratio = z;
          s.sample_rate_hz = ratio * kFn;
          s.samples =
              static_cast<std::size_t>(std::llround(decay_duration_s(z) * s.sample_rate_hz));
          s.amplitude = 1.0;
          s.phase_rad = 0.0;  // released from rest
          s.quantity = q;
          s.noise_std = std::pow(10.0, -snr / 20.0);  // SNR = 20 log10(A / sigma)
          p.samples = s.samples;
          p.crlb = sdofid::crlb_free_decay(sdofid::decay_crlb_input(s));
          out.push_back(std::move(p));
        }
      }
    }
  }
  return out;
}

// FRF table: 161 uniform lines over f_n [max(0.05, 1 - 8 zeta), 1 + 8 zeta], i.e. about 20 lines
// in the half-power band at every zeta (25 at zeta = 0.2). SNR = 20 log10(max |H| / sigma) with
// sigma^2 = E|E|^2 (circular complex noise).
std::vector<Point> frf_grid(bool quick) {
  const std::vector<FrfModel> models =
      quick
          ? std::vector<FrfModel>{FrfModel::kReceptance, FrfModel::kMobility,
                                  FrfModel::kTransmissibility}
          : std::vector<FrfModel>{
                FrfModel::kReceptance,       FrfModel::kMobility,         FrfModel::kAccelerance,
                FrfModel::kBaseRelative,     FrfModel::kTransmissibility, FrfModel::kEccentricMass,
                FrfModel::kTransmittedForce, FrfModel::kSeismometer,      FrfModel::kAccelerometer};
  const std::vector<double> zetas =
      quick ? std::vector<double>{0.01, 0.2} : std::vector<double>{0.001, 0.01, 0.05, 0.2};
  const std::vector<double> snrs =
      quick ? std::vector<double>{20} : std::vector<double>{10, 20, 40};
  std::vector<Point> out;
  std::size_t id = 0;
  for (FrfModel m : models) {
    for (double z : zetas) {
      for (double snr : snrs) {
        Point p;
        p.domain = Domain::kFrf;
        p.id = id++;
        p.zeta = z;
        p.snr_db = snr;
        p.model = m;
        auto& s = p.frf;
        s.natural_frequency_hz = kFn;
        s.damping_ratio = z;
        s.model = m;
        s.gain = 1.0;
        s.min_frequency_hz = kFn * std::max(0.05, 1.0 - 8.0 * z);
        s.max_frequency_hz = kFn * (1.0 + 8.0 * z);
        s.lines = 161;
        s.noise_std = 0.0;
        const sdofid::FrfRecord clean = sdofid::simulate_frf(s);
        double peak = 0.0;
        for (const auto& h : clean.response) peak = std::max(peak, std::abs(h));
        s.noise_std = peak * std::pow(10.0, -snr / 20.0);
        p.samples = s.lines;
        auto in = sdofid::frf_crlb_input(s);
        p.crlb = sdofid::crlb_frf(in);
        in.gain_treatment = sdofid::FrfGain::kUnknownReal;
        p.crlb_real_gain = sdofid::crlb_frf(in);
        p.bound = "complex G";
        out.push_back(std::move(p));
      }
    }
  }
  return out;
}

// Solves the symmetric positive definite system in place (Cholesky); false when not positive.
bool invert_spd(std::vector<double>& a, std::size_t n) {
  std::vector<double> l(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j <= i; ++j) {
      double s = a[i * n + j];
      for (std::size_t k = 0; k < j; ++k) s -= l[i * n + k] * l[j * n + k];
      if (i == j) {
        if (!(s > 1e-14)) return false;
        l[i * n + i] = std::sqrt(s);
      } else {
        l[i * n + j] = s / l[j * n + j];
      }
    }
  }
  // inv(L), then inv(A) = inv(L)^T inv(L).
  std::vector<double> li(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    li[i * n + i] = 1.0 / l[i * n + i];
    for (std::size_t j = 0; j < i; ++j) {
      double s = 0.0;
      for (std::size_t k = j; k < i; ++k) s -= l[i * n + k] * li[k * n + j];
      li[i * n + j] = s / l[i * n + i];
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      double s = 0.0;
      for (std::size_t k = std::max(i, j); k < n; ++k) s += li[k * n + i] * li[k * n + j];
      a[i * n + j] = s;
    }
  }
  return true;
}

// Bound of a receptance sweep with output noise sigma (noise-free input): Fisher information
// G^T G / sigma^2 over theta = (f_n, zeta, gain, offset, a, b), y = gain q + offset with the
// initial-state free response a EC + b ES of sdofid::free_basis added to q (the nuisance
// parameters fit_sweep estimates). dy/df_n and dy/dzeta by central differences of the
// simulation (relative step 1e-5), inverted after scaling to unit diagonal.
sdofid::CrlbResult sweep_crlb(const sdofid::SweepSimulation& sim, double sigma) {
  sdofid::CrlbResult r;
  sdofid::SweepSimulation s = sim;
  s.input_noise_std = s.output_noise_std = 0.0;
  const auto output = [](const sdofid::SweepSimulation& x) {
    return sdofid::simulate_sweep(x).channels.at(1).values;
  };
  const std::vector<double> y = output(s);
  const std::size_t n = y.size();
  constexpr double h = 1e-5;
  auto central = [&](double sdofid::SweepSimulation::*field) {
    sdofid::SweepSimulation up = s, dn = s;
    const double step = h * (s.*field);
    up.*field += step;
    dn.*field -= step;
    const auto yu = output(up), yd = output(dn);
    std::vector<double> d(n);
    for (std::size_t k = 0; k < n; ++k) d[k] = (yu[k] - yd[k]) / (2.0 * step);
    return d;
  };
  std::vector<std::vector<double>> g;
  g.push_back(central(&sdofid::SweepSimulation::natural_frequency_hz));
  g.push_back(central(&sdofid::SweepSimulation::damping_ratio));
  std::vector<double> dg(n), one(n, 1.0), ec(n), es(n);
  const double wn = sdofid::kTwoPi * s.natural_frequency_hz;
  for (std::size_t k = 0; k < n; ++k) {
    dg[k] = y[k] / s.gain;
    const auto b =
        sdofid::free_basis(static_cast<double>(k) / s.sample_rate_hz, wn, s.damping_ratio);
    ec[k] = s.gain * b.ec;
    es[k] = s.gain * b.es;
  }
  g.push_back(dg);
  g.push_back(one);
  g.push_back(ec);
  g.push_back(es);
  const std::size_t p = g.size();
  std::vector<double> j(p * p, 0.0);
  for (std::size_t a = 0; a < p; ++a)
    for (std::size_t b = 0; b <= a; ++b) {
      double sum = 0.0;
      for (std::size_t k = 0; k < n; ++k) sum += g[a][k] * g[b][k];
      j[a * p + b] = j[b * p + a] = sum;
    }
  std::vector<double> d(p);
  for (std::size_t a = 0; a < p; ++a) d[a] = 1.0 / std::sqrt(j[a * p + a]);
  for (std::size_t a = 0; a < p; ++a)
    for (std::size_t b = 0; b < p; ++b) j[a * p + b] *= d[a] * d[b];
  r.parameters = p;
  if (!invert_spd(j, p)) {
    r.note = "singular Fisher information";
    return r;
  }
  r.std_fn_hz = sigma * d[0] * std::sqrt(j[0]);
  r.std_zeta = sigma * d[1] * std::sqrt(j[p + 1]);
  r.rel_fn = r.std_fn_hz / s.natural_frequency_hz;
  r.rel_zeta = r.std_zeta / s.damping_ratio;
  r.corr_fn_zeta = j[1] / std::sqrt(j[0] * j[p + 1]);
  r.valid = std::isfinite(r.std_fn_hz) && std::isfinite(r.std_zeta);
  return r;
}

// Receptance sweeps, 1 -> 50 Hz linear in 10 s at 500 Hz (simulate_sweep's defaults), output noise
// only; SNR = 20 log10(max |y| / sigma) of the noiseless output.
std::vector<Point> sweep_grid(bool quick) {
  const std::vector<double> zetas =
      quick ? std::vector<double>{0.05} : std::vector<double>{0.01, 0.05, 0.2};
  const std::vector<double> snrs =
      quick ? std::vector<double>{20} : std::vector<double>{10, 20, 40};
  std::vector<Point> out;
  std::size_t id = 0;
  for (double z : zetas) {
    for (double snr : snrs) {
      Point p;
      p.domain = Domain::kSweep;
      p.id = id++;
      p.zeta = z;
      p.snr_db = snr;
      auto& s = p.sweep;
      s.natural_frequency_hz = kFn;
      s.damping_ratio = z;
      s.model = FrfModel::kReceptance;
      const auto clean = sdofid::simulate_sweep(s);
      double peak = 0.0;
      for (double v : clean.channels.at(1).values) peak = std::max(peak, std::abs(v));
      s.output_noise_std = peak * std::pow(10.0, -snr / 20.0);
      p.samples = clean.size();
      p.crlb = sweep_crlb(s, s.output_noise_std);
      out.push_back(std::move(p));
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// One realisation.

struct EstValue {
  std::string method;
  double fn = kNaN, fn_std = kNaN, zeta = kNaN, zeta_std = kNaN;
  bool valid = false;
  bool real_gain = false;  // frf_fit: the gain was fitted as real (its number "real_gain")
};

struct Realisation {
  bool identified = false;
  std::string error;
  EstValue recommended;
  std::vector<EstValue> estimates;
  std::optional<EstValue> reference;  // decays: kReference, whether or not identification failed
  // Decays: RSS of the bound's model over the whole record (profile_rss, amplitudes and offset
  // fitted) at the recommended estimate and at the reference's: which one the likelihood prefers.
  double rss_recommended = kNaN, rss_reference = kNaN;
  double seconds = 0.0;  // CPU time of the identification (this thread)
};

EstValue value_of(const sdofid::Estimate& e) {
  EstValue v;
  v.method = e.method;
  v.fn = e.natural_frequency_hz;
  v.fn_std = e.natural_frequency_hz_std;
  v.zeta = e.damping_ratio;
  v.zeta_std = e.damping_ratio_std;
  v.valid = e.valid;
  for (const auto& [name, value] : e.numbers)
    if (name == "real_gain") v.real_gain = value != 0.0;
  return v;
}

double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string loadavg() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  double a = kNaN, b = kNaN, c = kNaN;
  if (f) {
    if (std::fscanf(f, "%lf %lf %lf", &a, &b, &c) != 3) a = b = c = kNaN;
    std::fclose(f);
  }
  return fmt("%.2f %.2f %.2f", a, b, c);
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

Realisation run_one(const Point& p, std::size_t rep, std::uint64_t base_seed) {
  const std::uint64_t seed =
      splitmix(base_seed ^ splitmix(static_cast<std::uint64_t>(p.domain) * 0x100000000ULL +
                                    p.id * 100003ULL + rep));
  Realisation r;
  const double c0 = thread_cpu_s();
  sdofid::Expected<sdofid::Identification> id = std::unexpected(sdofid::Error{});
  switch (p.domain) {
    case Domain::kDecay: {
      auto s = p.decay;
      s.seed = seed;
      const auto rec = sdofid::simulate_free_decay(s);
      id = sdofid::identify_free_decay(rec, rec.channels.size() - 1);
      r.seconds = thread_cpu_s() - c0;
      sdofid::DecayFitOptions fo;
      fo.initial = {s.natural_frequency_hz, s.damping_ratio};
      const auto fit = sdofid::fit_free_decay(rec.time_s, rec.channels.back().values, fo);
      EstValue v;
      v.method = kReference;
      if (fit) {
        v.fn = fit->mode.natural_frequency_hz;
        v.fn_std = fit->mode.natural_frequency_hz_std;
        v.zeta = fit->mode.damping_ratio;
        v.zeta_std = fit->mode.damping_ratio_std;
        v.valid = fit->converged;
        const auto& x = rec.channels.back().values;
        r.rss_reference = sdofid::profile_rss(rec.time_s, x, v.fn, v.zeta, false);
        if (id)
          r.rss_recommended =
              sdofid::profile_rss(rec.time_s, x, id->recommended.natural_frequency_hz,
                                  id->recommended.damping_ratio, false);
      }
      r.reference = v;
      break;
    }
    case Domain::kFrf: {
      auto s = p.frf;
      s.seed = seed;
      const auto frf = sdofid::simulate_frf(s);
      sdofid::IdentifyOptions o;
      o.model = p.model;
      id = sdofid::identify_frf(frf, o);
      break;
    }
    case Domain::kSweep: {
      auto s = p.sweep;
      s.seed = seed;
      const auto rec = sdofid::simulate_sweep(s);
      sdofid::IdentifyOptions o;
      o.model = s.model;
      id = sdofid::identify_sweep(rec, 0, 1, false, o);
      break;
    }
  }
  if (p.domain != Domain::kDecay) r.seconds = thread_cpu_s() - c0;
  if (!id) {
    r.error = id.error().message;
    return r;
  }
  r.identified = true;
  r.recommended = value_of(id->recommended);
  for (const auto& e : id->estimates) r.estimates.push_back(value_of(e));
  return r;
}

// identify_frf fits a real gain when the complex gain's phase is consistent with 0 or 180 deg
// (the simulated gain is real): then one real gain is the nuisance parameter, and its bound (lower
// for f_n) is the one to compare with. Chosen per point by what most realisations did.
void choose_frf_bound(Point& p, const std::vector<Realisation>& reps) {
  std::size_t real = 0, fitted = 0;
  for (const auto& r : reps) {
    if (!r.identified || r.recommended.method != "frf_fit") continue;
    ++fitted;
    real += r.recommended.real_gain;
  }
  if (fitted > 0 && 2 * real > fitted) {
    p.crlb = p.crlb_real_gain;
    p.bound = "real G";
  }
}

// An error message with its numbers replaced by '#', to group failures.
std::string error_kind(const std::string& m) {
  static const std::regex number("[-+]?[0-9]+(\\.[0-9]+)?([eE][-+]?[0-9]+)?");
  return std::regex_replace(m, number, "#");
}

// ---------------------------------------------------------------------------------------------
// Statistics.

struct Stats {
  std::string method;
  std::size_t m = 0;         // realisations
  std::size_t failures = 0;  // no usable estimate (error, missing, invalid, non-finite)
  std::size_t gross = 0;     // usable but |error| > 10 CRLB in f_n or zeta
  bool has_fn = false, has_zeta = false;
  double bias_fn = kNaN, rmse_fn = kNaN, r_fn = kNaN, bias_z = kNaN, rmse_z = kNaN, r_z = kNaN;
  double r_fn_clean = kNaN, r_z_clean = kNaN;  // without the outliers
  std::size_t n_ok = 0, n_cov_fn = 0, n_cov_z = 0;
  double cov_fn = kNaN, cov_z = kNaN;
  std::map<std::string, std::size_t> chosen;  // "recommended": which method it was
  [[nodiscard]] double outlier_rate() const {
    return m ? double(failures + gross) / double(m) : kNaN;
  }
};

// Errors beyond kOutlierCrlbs bounds in f_n or zeta (each only where the estimator gives it).
bool beyond_bounds(const Point& p, double error_fn, double error_zeta, bool has_fn = true,
                   bool has_zeta = true) {
  return (has_fn && std::abs(error_fn) > kOutlierCrlbs * p.crlb.std_fn_hz) ||
         (has_zeta && std::abs(error_zeta) > kOutlierCrlbs * p.crlb.std_zeta);
}

// A usable estimate (valid, finite) that is an outlier by its error.
bool gross_error(const Point& p, const EstValue& e) {
  return e.valid && std::isfinite(e.fn) && std::isfinite(e.zeta) &&
         beyond_bounds(p, e.fn - kFn, e.zeta - p.zeta);
}

Stats compute_stats(const Point& p, const std::vector<Realisation>& reps, const std::string& method,
                    bool has_fn, bool has_zeta) {
  Stats s;
  s.method = method;
  s.m = reps.size();
  s.has_fn = has_fn;
  s.has_zeta = has_zeta;
  const double fn0 = kFn, z0 = p.zeta;
  const double cf = p.crlb.std_fn_hz, cz = p.crlb.std_zeta;
  double sf = 0, sf2 = 0, sz = 0, sz2 = 0, cf2 = 0, cz2 = 0;
  std::size_t n_clean = 0, in_fn = 0, in_z = 0;
  for (const auto& r : reps) {
    const EstValue* e = nullptr;
    if (method == kReference) {
      if (r.reference) e = &*r.reference;
    } else if (r.identified) {
      if (method == "recommended") {
        e = &r.recommended;
        s.chosen[r.recommended.method]++;
      } else {
        for (const auto& x : r.estimates)
          if (x.method == method) e = &x;
      }
    }
    const bool usable =
        e && e->valid && (!has_fn || std::isfinite(e->fn)) && (!has_zeta || std::isfinite(e->zeta));
    if (!usable) {
      ++s.failures;
      continue;
    }
    ++s.n_ok;
    const double ef = e->fn - fn0, ez = e->zeta - z0;
    if (has_fn) sf += ef, sf2 += ef * ef;
    if (has_zeta) sz += ez, sz2 += ez * ez;
    if (beyond_bounds(p, ef, ez, has_fn, has_zeta)) {
      ++s.gross;
    } else {
      ++n_clean;
      cf2 += ef * ef;
      cz2 += ez * ez;
    }
    // An infinite std (the record bounds the parameter on one side only) is reported and covers.
    if (has_fn && e->fn_std > 0) {
      ++s.n_cov_fn;
      in_fn += std::abs(ef) <= kZ95 * e->fn_std;
    }
    if (has_zeta && e->zeta_std > 0) {
      ++s.n_cov_z;
      in_z += std::abs(ez) <= kZ95 * e->zeta_std;
    }
  }
  if (s.n_ok > 0) {
    const double n = static_cast<double>(s.n_ok);
    if (has_fn) {
      s.bias_fn = sf / n;
      s.rmse_fn = std::sqrt(sf2 / n);
      s.r_fn = s.rmse_fn / cf;
    }
    if (has_zeta) {
      s.bias_z = sz / n;
      s.rmse_z = std::sqrt(sz2 / n);
      s.r_z = s.rmse_z / cz;
    }
  }
  if (n_clean > 0) {
    if (has_fn) s.r_fn_clean = std::sqrt(cf2 / double(n_clean)) / cf;
    if (has_zeta) s.r_z_clean = std::sqrt(cz2 / double(n_clean)) / cz;
  }
  if (s.n_cov_fn) s.cov_fn = double(in_fn) / double(s.n_cov_fn);
  if (s.n_cov_z) s.cov_z = double(in_z) / double(s.n_cov_z);
  return s;
}

// Wilson 95 % interval of a proportion.
std::pair<double, double> wilson(double p, std::size_t n) {
  if (n == 0 || !std::isfinite(p)) return {kNaN, kNaN};
  const double z = kZ95, nn = static_cast<double>(n);
  const double c = (p + z * z / (2 * nn)) / (1 + z * z / nn);
  const double h = z * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn)) / (1 + z * z / nn);
  return {c - h, c + h};
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double max_finite(const std::vector<double>& v) {
  double m = kNaN;
  for (double x : v)
    if (std::isfinite(x)) m = std::isfinite(m) ? std::max(m, x) : x;
  return m;
}

// ---------------------------------------------------------------------------------------------
// Output.

struct DomainResult {
  Domain domain;
  std::vector<Point> points;
  std::vector<std::vector<Realisation>> reps;  // [point][rep]
  std::vector<std::string> methods;            // estimator order (+ "recommended" last)
  std::vector<std::vector<Stats>> stats;       // [point][method]
  std::vector<std::string> failures;           // kinds of failed identifications
  double seconds = 0.0;
};

std::string point_label(const Point& p) {
  switch (p.domain) {
    case Domain::kDecay:
      return fmt("decay zeta=%g SNR=%g dB fs=%gf_n %s N=%zu", p.zeta, p.snr_db, p.fs_ratio,
                 quantity_name(p.quantity), p.samples);
    case Domain::kFrf:
      return fmt("FRF %s zeta=%g SNR=%g dB", std::string(sdofid::to_string(p.model)).c_str(),
                 p.zeta, p.snr_db);
    case Domain::kSweep:
      return fmt("sweep zeta=%g SNR=%g dB", p.zeta, p.snr_db);
  }
  return "";
}

std::vector<std::string> point_header(Domain d) {
  switch (d) {
    case Domain::kDecay:
      return {"zeta", "SNR dB", "fs/f_n", "quantity", "N"};
    case Domain::kFrf:
      return {"model", "zeta", "SNR dB", "bound"};
    case Domain::kSweep:
      return {"zeta", "SNR dB", "N"};
  }
  return {};
}

std::vector<std::string> point_cells(const Point& p) {
  switch (p.domain) {
    case Domain::kDecay:
      return {fmt("%g", p.zeta), fmt("%g", p.snr_db), fmt("%g", p.fs_ratio),
              quantity_name(p.quantity), fmt("%zu", p.samples)};
    case Domain::kFrf:
      return {std::string(sdofid::to_string(p.model)), fmt("%g", p.zeta), fmt("%g", p.snr_db),
              p.bound};
    case Domain::kSweep:
      return {fmt("%g", p.zeta), fmt("%g", p.snr_db), fmt("%zu", p.samples)};
  }
  return {};
}

std::string pct(double v, const char* f = "%.1f") {
  return std::isfinite(v) ? fmt(f, 100.0 * v) : "-";
}

// Verdicts against the targets, with the sampling error in mind.
enum class Verdict { kMet, kWithinNoise, kNotMet, kNA };
const char* verdict_text(Verdict v) {
  switch (v) {
    case Verdict::kMet:
      return "met";
    case Verdict::kWithinNoise:
      return "within sampling error";
    case Verdict::kNotMet:
      return "**NOT met**";
    case Verdict::kNA:
      return "n/a";
  }
  return "";
}

Verdict r_verdict(double r, std::size_t n) {
  if (!std::isfinite(r) || n == 0) return Verdict::kNA;
  if (r <= 1.1) return Verdict::kMet;
  return r / (1.0 + kZ95 / std::sqrt(2.0 * double(n))) <= 1.1 ? Verdict::kWithinNoise
                                                              : Verdict::kNotMet;
}

Verdict cov_verdict(double c, std::size_t n) {
  if (!std::isfinite(c) || n == 0) return Verdict::kNA;
  if (c >= 0.93 && c <= 0.97) return Verdict::kMet;
  const auto [lo, hi] = wilson(c, n);
  return (hi >= 0.93 && lo <= 0.97) ? Verdict::kWithinNoise : Verdict::kNotMet;
}

Verdict worst(std::initializer_list<Verdict> vs) {
  Verdict w = Verdict::kMet;
  for (Verdict v : vs) {
    if (v == Verdict::kNotMet) return v;
    if (v == Verdict::kWithinNoise || (v == Verdict::kNA && w == Verdict::kMet)) w = v;
  }
  return w;
}

std::string full_table(const DomainResult& d) {
  std::vector<std::string> h = point_header(d.domain);
  for (const char* c : {"estimator", "CRLB f_n %", "bias f_n /CRLB", "R f_n", "cov f_n %",
                        "CRLB zeta %", "bias zeta /CRLB", "R zeta", "cov zeta %",
                        "R f_n / zeta without outliers", "fail %", "outliers %", "CPU ms"})
    h.push_back(c);
  MarkdownTable t(h);
  for (std::size_t i = 0; i < d.points.size(); ++i) {
    const Point& p = d.points[i];
    double ms = 0;
    for (const auto& r : d.reps[i]) ms += r.seconds;
    ms = 1e3 * ms / double(std::max<std::size_t>(1, d.reps[i].size()));
    for (const Stats& s : d.stats[i]) {
      if (s.method == "recommended") continue;
      std::vector<std::string> row = point_cells(p);
      row.push_back(s.method);
      row.push_back(s.has_fn ? cell(100 * p.crlb.rel_fn, "%.2g") : "-");
      row.push_back(s.has_fn ? cell(s.bias_fn / p.crlb.std_fn_hz, "%.2f") : "-");
      row.push_back(s.has_fn ? cell(s.r_fn, "%.3g") : "-");
      row.push_back(pct(s.cov_fn));
      row.push_back(s.has_zeta ? cell(100 * p.crlb.rel_zeta, "%.2g") : "-");
      row.push_back(s.has_zeta ? cell(s.bias_z / p.crlb.std_zeta, "%.2f") : "-");
      row.push_back(s.has_zeta ? cell(s.r_z, "%.3g") : "-");
      row.push_back(pct(s.cov_z));
      row.push_back((s.has_fn ? cell(s.r_fn_clean, "%.3g") : "-") + " / " +
                    (s.has_zeta ? cell(s.r_z_clean, "%.3g") : "-"));
      row.push_back(pct(double(s.failures) / double(s.m)));
      row.push_back(pct(s.outlier_rate()));
      row.push_back(fmt("%.1f", ms));
      t.add(row);
    }
  }
  return t.str();
}

// Median (and worst) R of every estimator per SNR, over the points of the domain.
std::string summary_table(const DomainResult& d) {
  MarkdownTable t({"estimator", "SNR dB", "points", "median R f_n", "max R f_n", "median R zeta",
                   "max R zeta", "median R f_n / zeta without outliers", "median cov f_n %",
                   "median cov zeta %", "outliers %"});
  std::set<double> snrs;
  for (const auto& p : d.points) snrs.insert(p.snr_db);
  for (std::size_t m = 0; m < d.methods.size(); ++m) {
    for (double snr : snrs) {
      std::vector<double> rf, rz, cf, cz, rfc, rzc;
      std::size_t bad = 0, total = 0, n = 0;
      bool hf = false, hz = false;
      for (std::size_t i = 0; i < d.points.size(); ++i) {
        if (d.points[i].snr_db != snr) continue;
        const Stats& s = d.stats[i][m];
        ++n;
        hf |= s.has_fn;
        hz |= s.has_zeta;
        rf.push_back(s.r_fn);
        rz.push_back(s.r_z);
        rfc.push_back(s.r_fn_clean);
        rzc.push_back(s.r_z_clean);
        cf.push_back(s.cov_fn);
        cz.push_back(s.cov_z);
        bad += s.failures + s.gross;
        total += s.m;
      }
      t.add(
          {d.methods[m], fmt("%g", snr), fmt("%zu", n), hf ? cell(median(rf), "%.3g") : "-",
           hf ? cell(max_finite(rf), "%.3g") : "-", hz ? cell(median(rz), "%.3g") : "-",
           hz ? cell(max_finite(rz), "%.3g") : "-",
           (hf ? cell(median(rfc), "%.3g") : "-") + " / " + (hz ? cell(median(rzc), "%.3g") : "-"),
           pct(median(cf)), pct(median(cz)),
           pct(total ? double(bad) / double(total) : kNaN, "%.2f")});
    }
  }
  return t.str();
}

// The bound is a meaningful target only where it is small: both relative bounds <= 10 %.
bool informative(const Point& p) {
  return p.crlb.valid && p.crlb.rel_fn <= 0.1 && p.crlb.rel_zeta <= 0.1;
}

struct TargetSummary {
  std::size_t points = 0, met = 0, noise = 0, not_met = 0, not_met_uninformative = 0;
  // Not met, and the reference (kReference) misses R <= 1.1 or has outliers there too.
  std::size_t not_met_reference_too = 0;
  std::string table_fail, table_all;
};

// Coverage of an interval that may be wide but not short: at least 93 %.
Verdict honest_verdict(double c, std::size_t n) {
  if (!std::isfinite(c) || n == 0) return Verdict::kNA;
  if (c >= 0.93) return Verdict::kMet;
  return wilson(c, n).second >= 0.93 ? Verdict::kWithinNoise : Verdict::kNotMet;
}

// The recommended estimate at SNR >= 20 dB: R <= 1.1 (f_n and zeta), coverage 93-97 %, no
// outliers. Below 20 dB (`low`): no outliers outside the threshold region (where the bound is at
// most 10 % of f_n and zeta), and an honest std everywhere (coverage at least 93 %).
TargetSummary targets(const DomainResult& d, bool low = false) {
  TargetSummary ts;
  std::vector<std::string> h = point_header(d.domain);
  for (const char* c : {"CRLB zeta %", "recommended", "R f_n", "R zeta", "cov f_n % (95 % CI)",
                        "cov zeta % (95 % CI)", "outliers %", "verdict"})
    h.push_back(c);
  const auto ref_it = std::find(d.methods.begin(), d.methods.end(), kReference);
  const bool with_ref = ref_it != d.methods.end();
  if (with_ref) {
    h.push_back("MLE from the truth: R f_n / R zeta, outliers %");
    h.push_back("recommended a gross error, reference not: the reference significantly likelier");
  }
  MarkdownTable all(h), fail(h);
  const std::size_t rec = d.methods.size() - 1;
  for (std::size_t i = 0; i < d.points.size(); ++i) {
    const Point& p = d.points[i];
    if ((p.snr_db < 20) != low) continue;
    const Stats& s = d.stats[i][rec];
    const Verdict clean = s.failures + s.gross == 0 ? Verdict::kMet : Verdict::kNotMet;
    const Verdict v =
        low ? worst({honest_verdict(s.cov_fn, s.n_cov_fn), honest_verdict(s.cov_z, s.n_cov_z),
                     informative(p) ? clean : Verdict::kMet})
            : worst({r_verdict(s.r_fn, s.n_ok), r_verdict(s.r_z, s.n_ok),
                     cov_verdict(s.cov_fn, s.n_cov_fn), cov_verdict(s.cov_z, s.n_cov_z), clean});
    ++ts.points;
    if (v == Verdict::kMet) ++ts.met;
    if (v == Verdict::kWithinNoise) ++ts.noise;
    if (v == Verdict::kNotMet) ++ts.not_met, ts.not_met_uninformative += !informative(p);
    std::string chosen;
    for (const auto& [name, count] : s.chosen) {
      if (!chosen.empty()) chosen += ", ";
      chosen += count == s.m ? name : fmt("%s %zu", name.c_str(), count);
    }
    const auto ci = [](double c, std::size_t n) {
      const auto [lo, hi] = wilson(c, n);
      return std::isfinite(c) ? fmt("%.1f (%.0f-%.0f)", 100 * c, 100 * lo, 100 * hi)
                              : std::string("-");
    };
    std::vector<std::string> row = point_cells(p);
    row.push_back(cell(100 * p.crlb.rel_zeta, "%.2g") + (informative(p) ? "" : " (!)"));
    row.push_back(chosen.empty() ? "-" : chosen);
    row.push_back(cell(s.r_fn, "%.3g"));
    row.push_back(cell(s.r_z, "%.3g"));
    row.push_back(ci(s.cov_fn, s.n_cov_fn));
    row.push_back(ci(s.cov_z, s.n_cov_z));
    row.push_back(pct(s.outlier_rate()));
    row.push_back(verdict_text(v));
    if (with_ref) {
      const Stats& r = d.stats[i][static_cast<std::size_t>(ref_it - d.methods.begin())];
      row.push_back(cell(r.r_fn, "%.3g") + " / " + cell(r.r_z, "%.3g") + ", " +
                    pct(r.outlier_rate()));
      const Verdict rv = worst({r_verdict(r.r_fn, r.n_ok), r_verdict(r.r_z, r.n_ok),
                                r.failures + r.gross == 0 ? Verdict::kMet : Verdict::kNotMet});
      ts.not_met_reference_too += v == Verdict::kNotMet && rv == Verdict::kNotMet;
      // Where only the recommended estimate is a gross error: is it a worse optimum, or one the
      // likelihood cannot tell from the reference's? Significantly worse: its RSS over the whole
      // record exceeds the reference's by more than chi^2_1(0.95) = 3.84 sigma^2.
      const double sig2 = p.decay.noise_std * p.decay.noise_std;
      std::size_t only_ours = 0, ref_likelier = 0;
      for (const Realisation& x : d.reps[i]) {
        if (!x.identified || !x.reference || !gross_error(p, x.recommended)) continue;
        const EstValue& e = *x.reference;
        if (!e.valid || !std::isfinite(e.fn) || gross_error(p, e)) continue;
        ++only_ours;
        ref_likelier += x.rss_recommended - x.rss_reference > 3.84 * sig2;
      }
      row.push_back(only_ours ? fmt("%zu of %zu", ref_likelier, only_ours) : "-");
    }
    all.add(row);
    if (v != Verdict::kMet) fail.add(row);
  }
  ts.table_all = all.str();
  ts.table_fail = fail.empty() ? "" : fail.str();
  return ts;
}

std::string csv_rows(const DomainResult& d) {
  std::string out;
  for (std::size_t i = 0; i < d.points.size(); ++i) {
    const Point& p = d.points[i];
    for (const Stats& s : d.stats[i]) {
      out += fmt("%s,%s,%g,%g,%g,%s,%zu,", domain_name(p.domain),
                 p.domain == Domain::kFrf ? std::string(sdofid::to_string(p.model)).c_str() : "",
                 p.zeta, p.snr_db, p.fs_ratio,
                 p.domain == Domain::kDecay ? quantity_name(p.quantity) : "", p.samples);
      out += fmt("%s,%zu,%zu,%zu,%.6g,%.6g,%.6g,%.6g,%.6g,", s.method.c_str(), s.m, s.failures,
                 s.gross, p.crlb.std_fn_hz, s.bias_fn, s.rmse_fn, s.r_fn, s.r_fn_clean);
      out += fmt("%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%zu,%.6g,%zu\n", p.crlb.std_zeta, s.bias_z,
                 s.rmse_z, s.r_z, s.r_z_clean, s.cov_fn, s.n_cov_fn, s.cov_z, s.n_cov_z);
    }
  }
  return out;
}

std::string svg_r_vs_snr(const DomainResult& d, const std::string& title) {
  std::vector<SvgChart> panels(2);
  std::set<double> snr_set;
  for (const auto& p : d.points) snr_set.insert(p.snr_db);
  const std::vector<double> snrs(snr_set.begin(), snr_set.end());
  for (int k = 0; k < 2; ++k) {
    SvgChart& c = panels[k];
    c.title = title + (k == 0 ? ": R for f_n" : ": R for zeta");
    c.x_label = "SNR, dB (dots: grid points; line: their median)";
    c.y_label = "R = RMSE / CRLB";
    c.log_y = true;
    c.x_ticks = snrs;
    c.x_min = snrs.front() - 3;
    c.x_max = snrs.back() + 3;
    c.references = {{1.0, "R = 1 (the bound)", "#444"}, {1.1, "target 1.1", "#d62728"}};
    for (std::size_t m = 0; m + 1 < d.methods.size(); ++m) {
      bool any = false;
      SvgSeries med, dots;
      med.label = d.methods[m];
      med.color = dots.color = palette(m);
      dots.line = false;
      dots.marker_radius = 2.0;
      dots.opacity = 0.3;
      const double jitter = (double(m) - 0.5 * double(d.methods.size() - 2)) * 0.35;
      for (double snr : snrs) {
        std::vector<double> rs;
        for (std::size_t i = 0; i < d.points.size(); ++i) {
          if (d.points[i].snr_db != snr) continue;
          const Stats& s = d.stats[i][m];
          const double r = k == 0 ? (s.has_fn ? s.r_fn : kNaN) : (s.has_zeta ? s.r_z : kNaN);
          if (!std::isfinite(r)) continue;
          any = true;
          rs.push_back(r);
          dots.x.push_back(snr + jitter);
          dots.y.push_back(r);
        }
        med.x.push_back(snr + jitter);
        med.y.push_back(median(rs));
      }
      if (!any) continue;
      c.series.push_back(dots);
      c.series.push_back(med);
    }
  }
  return render_svg(panels);
}

std::string describe(Domain d, bool full_grid) {
  switch (d) {
    case Domain::kDecay:
      return "Free decays (simulate_free_decay): f_n = 10 Hz, amplitude A = 1 released from rest "
             "(displacement phase 0), white Gaussian noise, SNR = 20 log10(A / sigma) of the "
             "recorded "
             "quantity; length 5 time constants (8 of the slow exponential when over-damped), at "
             "most 200 "
             "cycles (zeta = 0.001 rings through its 20 s record, to 28 %). Grid: zeta x SNR x fs "
             "in "
             "{20, 100} f_n x {displacement, velocity, acceleration}" +
             std::string(
                 full_grid
                     ? " (the full cross product, --full-grid). "
                     : ", thinned: velocity and acceleration at fs = 20 f_n only (--full-grid "
                       "runs all 90 points). ") +
             "SNR of a velocity or acceleration record is that of its own amplitude A in "
             "simulate_free_decay's "
             "convention; for zeta >= 1 this A is not the peak of the record (an over-damped "
             "velocity record "
             "released from rest peaks at 0.27 A), so those points are harder than their SNR says. "
             "Bound: crlb_free_decay(decay_crlb_input(sim)), offset unknown, no drift (the "
             "estimator "
             "may still fit one).";
    case Domain::kFrf:
      return "FRF tables (simulate_frf): every model of THEORY.md section 4, f_n = 10 Hz, unit "
             "gain, 161 "
             "uniform lines on f_n [max(0.05, 1 - 8 zeta), 1 + 8 zeta] (about 20 lines in the "
             "half-power "
             "band), circular complex noise with E|E|^2 = sigma^2, SNR = 20 log10(max |H| / "
             "sigma). "
             "Bound: crlb_frf over every line with the noise of frf_crlb_input(sim); the gain "
             "unknown, complex "
             "(\"complex G\", frf_crlb_input's default) or, where identify_frf fitted a real gain "
             "in most "
             "realisations (it does when the fitted phase is consistent with 0 or 180 deg, as it "
             "is here), one "
             "real scale (\"real G\", FrfGain::kUnknownReal: lower for f_n).";
    case Domain::kSweep:
      return "Swept sines (simulate_sweep): receptance, f_n = 10 Hz, 1 -> 50 Hz linear in 10 s at "
             "500 Hz "
             "(5000 samples), noise-free input, white output noise, SNR = 20 log10(max |y| / "
             "sigma). "
             "identify_sweep time-domain route (recommended: sweep_time_fit; the FRF route's "
             "estimates "
             "from the whole-record H are listed too). Bound: numerical Fisher information of the "
             "noiseless output over (f_n, zeta, gain, offset, 2 initial-state amplitudes) by "
             "central "
             "differences of simulate_sweep (no library bound exists for sweeps).";
  }
  return "";
}

struct Args {
  bool quick = false, check = false, full_grid = false;
  std::size_t reps = 200;
  unsigned threads = 2;
  std::set<std::string> only{"decay", "frf", "sweep"};
  std::string markdown, csv, svg_dir;
  std::uint64_t seed = 20240601;
};

int usage() {
  std::fprintf(stderr,
               "usage: bench_accuracy [--quick] [--full-grid] [--reps M] [--threads T] [--only "
               "decay,frf,sweep] "
               "[--markdown FILE] [--csv FILE] [--svg-dir DIR] [--seed S] [--check]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  bool reps_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view k = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (k == "--quick") {
      a.quick = true;
    } else if (k == "--check") {
      a.check = true;
    } else if (k == "--full-grid") {
      a.full_grid = true;
    } else if (k == "--reps" || k == "--threads" || k == "--only" || k == "--markdown" ||
               k == "--csv" || k == "--svg-dir" || k == "--seed") {
      const char* v = value();
      if (!v) return usage();
      if (k == "--reps") a.reps = std::strtoul(v, nullptr, 10), reps_given = true;
      if (k == "--threads") a.threads = static_cast<unsigned>(std::strtoul(v, nullptr, 10));
      if (k == "--markdown") a.markdown = v;
      if (k == "--csv") a.csv = v;
      if (k == "--svg-dir") a.svg_dir = v;
      if (k == "--seed") a.seed = std::strtoull(v, nullptr, 10);
      if (k == "--only") {
        a.only.clear();
        std::string s = v;
        for (std::size_t pos = 0; pos <= s.size();) {
          const std::size_t c = std::min(s.find(',', pos), s.size());
          a.only.insert(s.substr(pos, c - pos));
          pos = c + 1;
        }
      }
    } else {
      return usage();
    }
  }
  if (a.quick && !reps_given) a.reps = 10;
  if (a.reps < 2) return usage();

  const auto wall0 = std::chrono::steady_clock::now();
  std::vector<DomainResult> results;
  bool problems = false;
  for (Domain dom : {Domain::kDecay, Domain::kFrf, Domain::kSweep}) {
    if (!a.only.count(domain_name(dom))) continue;
    DomainResult d;
    d.domain = dom;
    d.points = dom == Domain::kDecay ? decay_grid(a.quick, a.full_grid)
               : dom == Domain::kFrf ? frf_grid(a.quick)
                                     : sweep_grid(a.quick);
    for (const auto& p : d.points) {
      if (!p.crlb.valid) {
        std::fprintf(stderr, "warning: no valid bound for %s: %s\n", point_label(p).c_str(),
                     p.crlb.note.c_str());
      }
    }
    d.reps.assign(d.points.size(), std::vector<Realisation>(a.reps));
    const std::size_t jobs = d.points.size() * a.reps;
    const auto t0 = std::chrono::steady_clock::now();
    std::fprintf(stderr, "%s: %zu points x %zu realisations on %u threads\n", domain_name(dom),
                 d.points.size(), a.reps, a.threads);
    parallel_for(
        jobs, a.threads,
        [&](std::size_t j) {
          const std::size_t pi = j / a.reps, r = j % a.reps;
          d.reps[pi][r] = run_one(d.points[pi], r, a.seed);
        },
        [&](std::size_t done, std::size_t total) {
          const double el =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          const double eta = done ? el * double(total - done) / double(done) : 0.0;
          std::fprintf(stderr, "  %s: %zu/%zu (%.0f %%), %.0f s elapsed, about %.0f s left\n",
                       domain_name(dom), done, total, 100.0 * double(done) / double(total), el,
                       eta);
        },
        a.quick ? 1.0 : 10.0);
    d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    if (dom == Domain::kFrf)
      for (std::size_t i = 0; i < d.points.size(); ++i) choose_frf_bound(d.points[i], d.reps[i]);
    // Estimator names in report order, and which parameters each reports at all.
    std::set<std::string> has_fn, has_z;
    for (const auto& pr : d.reps)
      for (const auto& r : pr)
        for (const auto& e : r.estimates) {
          if (std::find(d.methods.begin(), d.methods.end(), e.method) == d.methods.end())
            d.methods.push_back(e.method);
          if (std::isfinite(e.fn)) has_fn.insert(e.method);
          if (std::isfinite(e.zeta)) has_z.insert(e.method);
        }
    // Only estimators of f_n or zeta (spectrum_peak reports f_d only).
    std::erase_if(d.methods,
                  [&](const std::string& m) { return !has_fn.count(m) && !has_z.count(m); });
    // Decays carry the reference fit (run_one sets it for every realisation).
    for (const char* m : {dom == Domain::kDecay ? kReference : nullptr, "recommended"}) {
      if (m == nullptr) continue;
      d.methods.push_back(m);
      has_fn.insert(m);
      has_z.insert(m);
    }
    d.stats.resize(d.points.size());
    for (std::size_t i = 0; i < d.points.size(); ++i)
      for (const auto& m : d.methods)
        d.stats[i].push_back(
            compute_stats(d.points[i], d.reps[i], m, has_fn.count(m), has_z.count(m)));
    // Errors that made whole identifications fail: print a few.
    std::map<std::string, std::pair<std::size_t, std::string>> errors;  // kind -> count, an example
    for (const auto& pr : d.reps)
      for (const auto& r : pr)
        if (!r.identified) {
          auto& e = errors[error_kind(r.error)];
          if (e.first++ == 0) e.second = r.error;
        }
    for (const auto& [kind, e] : errors) {
      std::fprintf(stderr, "  %s: %zu identifications failed like: %s\n", domain_name(dom), e.first,
                   e.second.c_str());
      d.failures.push_back(fmt("%zu x \"%s\"", e.first, e.second.c_str()));
    }
    results.push_back(std::move(d));
  }
  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  // ---- Markdown.
  std::string md;
  md += "## Accuracy\n\n";
  md +=
      fmt("Monte Carlo: %zu seeded realisations per point (base seed %llu), %u worker threads, "
          "%.0f s wall and %.0f s CPU in all (load average at the end: %s)%s.\n\n",
          a.reps, static_cast<unsigned long long>(a.seed), a.threads, total_s, process_cpu_s(),
          loadavg().c_str(),
          a.quick ? " (**--quick smoke run: too few realisations to judge the targets**)" : "");
  md +=
      "Definitions. Error = estimate - truth. R = RMSE / CRLB per parameter (the sampling error "
      "of R is about R / sqrt(2M)); bias in units of the CRLB. A realisation *fails* for an "
      "estimator when the identification returns an error, or the estimator is missing, marked "
      "invalid or not finite; an *outlier* is a failure or an error beyond 10 CRLB in f_n or "
      "zeta; the outlier rate counts both. Bias, RMSE and R are over the non-failed "
      "realisations, outliers included (a single gross error dominates R: the columns \"without "
      "outliers\" give R over the rest). Coverage: share of the realisations with a reported std "
      "in which |error| <= 1.96 std (only for estimators that report a std; an infinite std, "
      "which identify_free_decay reports where the record bounds zeta only from below, covers). "
      "The CRLB columns are "
      "the bound's relative std in %. \"recommended\" is Identification::recommended, whichever "
      "estimator that was. bench/accuracy.csv has the absolute bias and RMSE of every row. "
      "\"CPU ms\": mean CPU time of one identification on its worker thread (the decay fit's "
      "helper thread not counted).\n\n";
  md +=
      "The bounds are the library's crlb_free_decay / crlb_frf (C++), for the nuisance parameters "
      "and the noise "
      "of the simulated record; tests/crlb_test.cpp cross-checks them against the reference "
      "implementation "
      "../shared/crlb.py (AgreesWithReferencePython).\n\n";
  md +=
      "Decays also have a reference row, `mle_from_truth`: fit_free_decay of the bound's own model "
      "(one mode, offset, no drift) to the whole record, started at the true f_n and zeta. No "
      "estimator knows the truth, so this is not a competitor; it shows what the likelihood itself "
      "allows. Where the bound is small it is attained (R near 1); where this fit's R also exceeds "
      "1.1, or it has outliers, the bound is not attainable at that noise and length (the "
      "threshold region, where the maximum-likelihood estimate is no longer efficient), and no "
      "estimator can be expected to meet it. It never fails an identification: its outliers count "
      "only gross errors and fits that did not converge. There it is also optimistic: started at "
      "the truth it may stay in a local optimum near it while the likelihood's highest lies "
      "elsewhere. The last column of the targets tables counts the records where the recommended "
      "estimate is a gross error and the reference is not, and in how many of them the "
      "reference is significantly likelier: its RSS over the whole record (profile_rss of the "
      "bound's model at each estimate) lower by more than 3.84 sigma^2, the 95 % "
      "likelihood-ratio threshold. Where it is not, the likelihood cannot tell the two apart: "
      "the gross error is the record's, not the estimator's.\n\n";
  std::string target_text;
  for (const auto& d : results) {
    if (d.domain == Domain::kSweep) continue;
    const TargetSummary ts = targets(d);
    target_text += fmt(
        "- %s: the recommended estimate meets every target at %zu of %zu points with SNR >= 20 dB; "
        "%zu more only within the sampling error of %zu realisations; %zu not met (%zu of them "
        "where the bound itself exceeds 10 %% of f_n or zeta, marked (!))%s.\n",
        d.domain == Domain::kDecay ? "Free decays" : "FRF tables", ts.met, ts.points, ts.noise,
        a.reps, ts.not_met, ts.not_met_uninformative,
        d.domain == Domain::kDecay
            ? fmt("; at %zu of the %zu the maximum-likelihood fit started at the truth misses R "
                  "<= 1.1 or has outliers as well",
                  ts.not_met_reference_too, ts.not_met)
                  .c_str()
            : "");
  }
  md += "### Targets (recommended estimate, SNR >= 20 dB)\n\n";
  md +=
      "Targets: R <= 1.1 for f_n and zeta, coverage of the 95 % interval 93-97 %, no outliers. "
      "\"within "
      "sampling error\": the target lies inside the 95 % sampling interval of the measured "
      "value.\n\n" +
      target_text + "\n";
  for (const auto& d : results) {
    if (d.domain == Domain::kSweep) continue;
    const TargetSummary ts = targets(d);
    if (!ts.table_fail.empty()) {
      md += fmt("Points where a %s target is not plainly met:\n\n",
                d.domain == Domain::kDecay ? "decay" : "FRF");
      md += ts.table_fail + "\n";
    }
    md += fmt("<details><summary>Every %s point at SNR >= 20 dB</summary>\n\n",
              domain_name(d.domain)) +
          ts.table_all + "\n</details>\n\n";
  }
  md += "### Targets below 20 dB SNR (recommended estimate)\n\n";
  md +=
      "Targets: no outliers outside the threshold region (points where the bound itself is at most "
      "10 % of f_n and zeta), and an honest, if wide, standard error: coverage of the 95 % "
      "interval at least 93 % (refused records report none and do not count; an infinite std "
      "covers).\n\n";
  for (const auto& d : results) {
    const TargetSummary ts = targets(d, true);
    if (ts.points == 0) continue;
    md += fmt(
        "- %s: met at %zu of %zu points below 20 dB; %zu more only within the sampling error; %zu "
        "not met.\n",
        d.domain == Domain::kDecay ? "Free decays"
        : d.domain == Domain::kFrf ? "FRF tables"
                                   : "Swept sines",
        ts.met, ts.points, ts.noise, ts.not_met);
  }
  md += "\n";
  for (const auto& d : results) {
    const TargetSummary ts = targets(d, true);
    if (ts.points == 0) continue;
    if (!ts.table_fail.empty()) {
      md += fmt("Points below 20 dB where a %s target is not plainly met:\n\n",
                domain_name(d.domain));
      md += ts.table_fail + "\n";
    }
    md += fmt("<details><summary>Every %s point below 20 dB</summary>\n\n", domain_name(d.domain)) +
          ts.table_all + "\n</details>\n\n";
  }
  for (const auto& d : results) {
    const char* title = d.domain == Domain::kDecay ? "Free decays"
                        : d.domain == Domain::kFrf ? "FRF tables"
                                                   : "Swept sines";
    md += fmt("### %s\n\n", title);
    md += describe(d.domain, a.full_grid) + "\n\n";
    md += fmt("%zu points, %.0f s. Median and worst R over the points, per SNR:\n\n",
              d.points.size(), d.seconds);
    md += summary_table(d) + "\n";
    if (!d.failures.empty()) {
      md +=
          "Identifications that returned an error (every estimator fails then), by kind, with one "
          "example:\n\n";
      for (const auto& f : d.failures) md += "- " + f + "\n";
      md += "\n";
    }
    if (!a.svg_dir.empty())
      md += fmt("![R against SNR](accuracy_%s.svg)\n\n", domain_name(d.domain));
    md +=
        fmt("<details><summary>Every %s point and estimator</summary>\n\n", domain_name(d.domain)) +
        full_table(d) + "\n</details>\n\n";
  }
  if (!a.markdown.empty() && !write_file(a.markdown, md)) {
    std::fprintf(stderr, "cannot write %s\n", a.markdown.c_str());
    problems = true;
  }
  if (a.markdown.empty()) std::fputs(md.c_str(), stdout);
  if (!a.csv.empty()) {
    std::string csv =
        "domain,model,zeta,snr_db,fs_ratio,quantity,samples,estimator,realisations,failures,gross_"
        "errors,"
        "crlb_fn_hz,bias_fn_hz,rmse_fn_hz,r_fn,r_fn_without_outliers,crlb_zeta,bias_zeta,rmse_zeta,"
        "r_zeta,"
        "r_zeta_without_outliers,coverage_fn,n_coverage_fn,coverage_zeta,n_coverage_zeta\n";
    for (const auto& d : results) csv += csv_rows(d);
    if (!write_file(a.csv, csv)) {
      std::fprintf(stderr, "cannot write %s\n", a.csv.c_str());
      problems = true;
    }
  }
  if (!a.svg_dir.empty()) {
    for (const auto& d : results) {
      const std::string path = a.svg_dir + "/accuracy_" + domain_name(d.domain) + ".svg";
      const char* title = d.domain == Domain::kDecay ? "Free decays"
                          : d.domain == Domain::kFrf ? "FRF tables"
                                                     : "Sweeps";
      if (!write_file(path, svg_r_vs_snr(d, title))) {
        std::fprintf(stderr, "cannot write %s\n", path.c_str());
        problems = true;
      }
    }
  }

  // ---- --check (the CTest smoke run): the bounds exist, and the recommended estimate at 20 dB and
  // above is sane where the bound is informative (both relative bounds <= 10 %): identified in >=
  // 90 % of the realisations with R <= 3 (the strict targets are reported above, not enforced).
  int failed_checks = 0;
  if (a.check) {
    for (const auto& d : results) {
      for (std::size_t i = 0; i < d.points.size(); ++i) {
        const Point& p = d.points[i];
        if (!p.crlb.valid) {
          std::fprintf(stderr, "CHECK FAILED: no valid bound for %s\n", point_label(p).c_str());
          ++failed_checks;
          continue;
        }
        if (p.snr_db < 20 || !informative(p)) continue;
        const Stats& s = d.stats[i].back();
        const bool ok = double(s.failures) <= 0.1 * double(s.m) && s.r_fn <= 3.0 && s.r_z <= 3.0;
        if (!ok) {
          std::fprintf(stderr,
                       "CHECK FAILED: %s: recommended failed %zu/%zu, R f_n %.3g, R zeta %.3g\n",
                       point_label(p).c_str(), s.failures, s.m, s.r_fn, s.r_z);
          ++failed_checks;
        }
        // Decays: the recommended estimate is the maximum-likelihood one, as the reference fit
        // started at the truth finds it (same records: their R agree far closer than their
        // sampling error).
        const auto ref = std::find(d.methods.begin(), d.methods.end(), kReference);
        if (ref == d.methods.end()) continue;
        const Stats& r = d.stats[i][static_cast<std::size_t>(ref - d.methods.begin())];
        const auto close = [](double x, double y) { return std::abs(x / y - 1.0) <= 0.1; };
        if (r.failures != 0 || !close(s.r_fn, r.r_fn) || !close(s.r_z, r.r_z)) {
          std::fprintf(stderr,
                       "CHECK FAILED: %s: R f_n %.3g / zeta %.3g, the reference's %.3g / %.3g "
                       "(%zu failed)\n",
                       point_label(p).c_str(), s.r_fn, s.r_z, r.r_fn, r.r_z, r.failures);
          ++failed_checks;
        }
      }
    }
    std::fprintf(stderr, "%d check(s) failed\n", failed_checks);
  }
  return problems || failed_checks ? 1 : 0;
}
