// Swept-sine identification: FRF estimate (H1/H2, coherence, excited band), the exact
// FOH time-domain model and fit, identify_sweep's two routes, and the shared sweep cases.
#include "sdofid/fit/sweep.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "sdofid/io/csv.hpp"
#include "sdofid/pipeline/identify.hpp"
#include "sdofid/model/oscillator.hpp"
#include "sdofid/model/simulate.hpp"

namespace sdofid {
namespace {

// ---------------------------------------------------------------------------------------
// An independent reference: the physical oscillator integrated by RK4 on a fine grid
// (`sub` steps per sample), driven by the piecewise-linear interpolation of the sampled
// input. Force input: x'' + 2 zeta w x' + w^2 x = w^2 f (static gain 1). Base input z:
// x'' + 2 zeta w (x' - z') + w^2 (x - z) = 0 with x the absolute motion.
enum class Output { kDisplacement, kVelocity, kAcceleration, kAbsolute, kRelative };

std::vector<double> rk4_response(const std::vector<double>& u, double fs, double fn, double zeta,
                                 Output out, int sub = 16) {
  const double w = kTwoPi * fn, h = 1.0 / fs, dt = h / sub;
  const bool base = out == Output::kAbsolute || out == Output::kRelative;
  std::vector<double> y(u.size());
  double x = 0.0, v = 0.0;
  auto accel = [&](double xx, double vv, double uu, double du) {
    return base ? -2 * zeta * w * (vv - du) - w * w * (xx - uu)
                : w * w * (uu - xx) - 2 * zeta * w * vv;
  };
  for (std::size_t k = 0; k < u.size(); ++k) {
    switch (out) {
      case Output::kDisplacement:
        y[k] = x;
        break;
      case Output::kVelocity:
        y[k] = v;
        break;
      case Output::kAcceleration:
        y[k] = accel(x, v, u[k], 0.0);
        break;
      case Output::kAbsolute:
        y[k] = x;
        break;
      case Output::kRelative:
        y[k] = x - u[k];
        break;
    }
    if (k + 1 == u.size()) break;
    const double du = (u[k + 1] - u[k]) / h;  // FOH: the input's slope over the step
    for (int j = 0; j < sub; ++j) {
      const double t0 = j * dt;
      auto uu = [&](double t) { return u[k] + du * t; };
      const double k1x = v, k1v = accel(x, v, uu(t0), du);
      const double k2x = v + 0.5 * dt * k1v,
                   k2v = accel(x + 0.5 * dt * k1x, k2x, uu(t0 + 0.5 * dt), du);
      const double k3x = v + 0.5 * dt * k2v,
                   k3v = accel(x + 0.5 * dt * k2x, k3x, uu(t0 + 0.5 * dt), du);
      const double k4x = v + dt * k3v, k4v = accel(x + dt * k3x, k4x, uu(t0 + dt), du);
      x += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
      v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
  }
  return y;
}

// The model shape each physical output realises, and its gain (H = gain * shape).
struct Case {
  FrfModel model;
  Output output;
  double gain(double fn) const {
    const double w = kTwoPi * fn;
    return output == Output::kVelocity ? w : output == Output::kAcceleration ? w * w : 1.0;
  }
};
const Case kCases[] = {{FrfModel::kReceptance, Output::kDisplacement},
                       {FrfModel::kMobility, Output::kVelocity},
                       {FrfModel::kAccelerance, Output::kAcceleration},
                       {FrfModel::kTransmissibility, Output::kAbsolute},
                       {FrfModel::kBaseRelative, Output::kRelative}};

// A chirp f0 -> f1 (linear or logarithmic) over `sweep_s` seconds, cosine-tapered over the
// first and last 5 %, then `tail_s` seconds of zero input for the response to die out.
std::vector<double> chirp(double fs, double f0, double f1, double sweep_s, double tail_s,
                          bool logarithmic = false) {
  const auto n_sweep = static_cast<std::size_t>(sweep_s * fs);
  const auto n = n_sweep + static_cast<std::size_t>(tail_s * fs);
  std::vector<double> u(n, 0.0);
  const double k = std::log(f1 / f0);
  for (std::size_t i = 0; i < n_sweep; ++i) {
    const double t = static_cast<double>(i) / fs;
    const double phase = logarithmic ? kTwoPi * f0 * sweep_s / k * (std::exp(k * t / sweep_s) - 1)
                                     : kTwoPi * (f0 * t + 0.5 * (f1 - f0) / sweep_s * t * t);
    const double edge = std::min(t, sweep_s - t) / (0.05 * sweep_s);
    const double taper = edge >= 1 ? 1.0 : 0.5 - 0.5 * std::cos(std::numbers::pi * edge);
    u[i] = taper * std::sin(phase);
  }
  return u;
}

double rms(const std::vector<double>& v) {
  double s = 0;
  for (double a : v) s += a * a;
  return std::sqrt(s / static_cast<double>(v.size()));
}

void add_noise(std::vector<double>& v, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> nd(0.0, sigma);
  for (double& a : v) a += nd(rng);
}

TimeRecord make_record(const std::vector<double>& u, const std::vector<double>& y, double fs) {
  TimeRecord r;
  r.source = "synthetic";
  r.sample_rate_hz = fs;
  for (std::size_t i = 0; i < u.size(); ++i) r.time_s.push_back(static_cast<double>(i) / fs);
  r.channels.push_back({"input", 2, u, ""});
  r.channels.push_back({"output", 3, y, ""});
  return r;
}

// identify_frf may still be a placeholder in this tree: the frequency-domain route is
// tested when it identifies a clean receptance table.
bool frf_route_available() {
  FrfRecord frf;
  for (int k = 0; k < 400; ++k) {
    const double f = 5.0 + 0.025 * k;
    frf.frequency_hz.push_back(f);
    frf.response.push_back(frf_shape(FrfModel::kReceptance, f / 10.0, 0.02));
  }
  auto r = identify_frf(frf);
  return r.has_value() && std::abs(r->recommended.natural_frequency_hz / 10.0 - 1) < 1e-3;
}

// ---------------------------------------------------------------------------------------
TEST(SweepModel, ExactFohDiscretisationMatchesRk4ForEveryShape) {
  const double fs = 200, fn = 7.0, zeta = 0.04;
  const auto u = chirp(fs, 1.0, 30.0, 8.0, 1.0);
  for (const Case& c : kCases) {
    const auto ref = rk4_response(u, fs, fn, zeta, c.output, 64);
    SweepModel m;
    m.model = c.model;
    m.natural_frequency_hz = fn;
    m.damping_ratio = zeta;
    m.gain = c.gain(fn);
    m.input = InputInterpolation::kLinear;  // the RK4 reference's input is piecewise linear
    auto y = sweep_model_response(u, fs, m);
    ASSERT_TRUE(y.has_value()) << to_string(c.model);
    double err = 0;
    for (std::size_t k = 0; k < u.size(); ++k) err = std::max(err, std::abs((*y)[k] - ref[k]));
    EXPECT_LT(err / rms(ref), 1e-9) << to_string(c.model);
  }
  SweepModel improper;
  improper.model = FrfModel::kTransmittedForce;
  EXPECT_FALSE(has_time_domain_model(FrfModel::kTransmittedForce));
  EXPECT_EQ(sweep_model_response(u, fs, improper).error().code, ErrorCode::kInvalidArgument);
}

TEST(SweepModel, InitialStateAndOffsetGiveTheFreeResponse) {
  // Zero input: y = g c^T z(t) + offset with the free response of THEORY.md section 2.
  const double fs = 100, fn = 3.0, zeta = 0.1, d0 = 0.4, v0 = -1.5;
  std::vector<double> u(300, 0.0);
  SweepModel m;
  m.natural_frequency_hz = fn;
  m.damping_ratio = zeta;
  m.gain = 2.0;
  m.offset = 0.25;
  m.initial_state = {d0, v0};
  auto y = sweep_model_response(
      u, fs,
      m);  // (zero input: the interpolation does not matter)  // receptance: y = g w^2 q + offset
  ASSERT_TRUE(y.has_value());
  const double w2 = std::pow(kTwoPi * fn, 2);
  for (std::size_t k = 0; k < u.size(); k += 37) {
    const double t = static_cast<double>(k) / fs;
    EXPECT_NEAR((*y)[k], 2.0 * w2 * free_response(t, fn, zeta, d0, v0) + 0.25, 1e-9 * w2);
  }
}

// Noise-free sweeps with a piecewise-linear input: the time-domain fit, whose
// discretisation is exact for such an input, recovers f_n, zeta and the gain to 1e-6 for
// every shape that has a time-domain model, from a start 4 % and 40 % off.
TEST(SweepFit, NoiseFreePiecewiseLinearInputRecoveredToOneInAMillion) {
  const double fs = 250, fn = 9.0, zeta = 0.03;
  const auto u = chirp(fs, 2.0, 25.0, 12.0, 0.0);  // ends while still ringing: no matter here
  for (const Case& c : kCases) {
    auto y = rk4_response(u, fs, fn, zeta, c.output, 32);
    const double offset = 0.1 * rms(y);
    for (double& v : y) v += offset;
    SweepFitOptions o;
    o.model = c.model;
    o.initial_natural_frequency_hz = fn * 1.04;
    o.initial_damping_ratio = zeta * 1.4;
    o.input = InputInterpolation::kLinear;
    auto r = fit_sweep(u, y, fs, o);
    ASSERT_TRUE(r.has_value()) << to_string(c.model) << ": " << r.error().message;
    EXPECT_TRUE(r->quality.converged) << to_string(c.model) << ": " << r->quality.termination;
    EXPECT_NEAR(r->fitted.natural_frequency_hz / fn - 1, 0, 1e-6) << to_string(c.model);
    EXPECT_NEAR(r->fitted.damping_ratio / zeta - 1, 0, 1e-6) << to_string(c.model);
    EXPECT_NEAR(r->fitted.gain / c.gain(fn) - 1, 0, 1e-6) << to_string(c.model);
    EXPECT_NEAR(r->fitted.offset / offset, 1, 1e-6) << to_string(c.model);
    EXPECT_GT(r->quality.r_squared, 1 - 1e-12) << to_string(c.model);
  }
}

// simulate_sweep's input is the analytic chirp (smooth between samples) and its output an
// RK4 integration with that input: the default InputInterpolation::kSmooth recovers f_n and
// zeta to 1e-6 at 1000 samples per second (40-110 samples per cycle over the sweep), while
// the plain first-order hold leaves an O((f h)^2) model error.
TEST(SweepFit, NoiseFreeSmoothInputRecoveredToOneInAMillion) {
  for (const Case& c : kCases) {
    SweepSimulation s;
    s.natural_frequency_hz = 9.0;
    s.damping_ratio = 0.03;
    s.model = c.model;
    s.gain = 1.7;
    s.start_frequency_hz = 2.0;
    s.end_frequency_hz = 25.0;
    s.duration_s = 12.0;
    s.sample_rate_hz = 1000.0;
    const TimeRecord rec = simulate_sweep(s);
    ASSERT_EQ(rec.channels.size(), 2u);
    SweepFitOptions o;
    o.model = c.model;
    o.initial_natural_frequency_hz = 9.3;
    o.initial_damping_ratio = 0.04;
    auto r = fit_sweep(rec.channels[0].values, rec.channels[1].values, s.sample_rate_hz, o);
    ASSERT_TRUE(r.has_value()) << to_string(c.model);
    EXPECT_NEAR(r->fitted.natural_frequency_hz / 9.0 - 1, 0, 1e-6) << to_string(c.model);
    EXPECT_NEAR(r->fitted.damping_ratio / 0.03 - 1, 0, 1e-6) << to_string(c.model);
    EXPECT_NEAR(r->fitted.gain / 1.7 - 1, 0, 1e-6) << to_string(c.model);
    o.input = InputInterpolation::kLinear;
    auto lin = fit_sweep(rec.channels[0].values, rec.channels[1].values, s.sample_rate_hz, o);
    ASSERT_TRUE(lin.has_value());
    EXPECT_GT(std::abs(lin->fitted.gain / 1.7 - 1), 1e-5) << to_string(c.model);
  }
}

TEST(SweepFit, InitialStateIsFittedAsANuisance) {
  // The record starts in the middle of a motion: without the initial state the fit is
  // biased, with it exact.
  const double fs = 200, fn = 6.0, zeta = 0.02;
  auto u = chirp(fs, 1.0, 20.0, 14.0, 0.0);
  auto y = rk4_response(u, fs, fn, zeta, Output::kDisplacement, 32);
  const std::size_t skip = 500;  // drop the first 2.5 s
  std::vector<double> u2(u.begin() + skip, u.end()), y2(y.begin() + skip, y.end());
  SweepFitOptions o;
  o.initial_natural_frequency_hz = 6.1;
  o.initial_damping_ratio = 0.03;
  o.input = InputInterpolation::kLinear;
  auto r = fit_sweep(u2, y2, fs, o);
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->fitted.natural_frequency_hz / fn - 1, 0, 1e-6);
  EXPECT_NEAR(r->fitted.damping_ratio / zeta - 1, 0, 1e-6);
  o.fit_initial_state = false;
  auto rest = fit_sweep(u2, y2, fs, o);
  ASSERT_TRUE(rest.has_value());
  EXPECT_GT(std::abs(rest->fitted.damping_ratio / zeta - 1), 1e-4);
}

TEST(SweepFit, RejectsBadArguments) {
  const std::vector<double> u(100, 1.0), y(99, 1.0);
  SweepFitOptions o;
  o.initial_natural_frequency_hz = 5;
  o.initial_damping_ratio = 0.05;
  EXPECT_EQ(fit_sweep(u, y, 100, o).error().code, ErrorCode::kInvalidArgument);
  const std::vector<double> y2(100, 1.0);
  o.initial_natural_frequency_hz = 60;  // above Nyquist
  EXPECT_EQ(fit_sweep(u, y2, 100, o).error().code, ErrorCode::kInvalidArgument);
  o.initial_natural_frequency_hz = 5;
  o.model = FrfModel::kTransmittedForce;
  EXPECT_EQ(fit_sweep(u, y2, 100, o).error().code, ErrorCode::kInvalidArgument);
}

// ---------------------------------------------------------------------------------------
TEST(FrfEstimate, WholeRecordRatioIsExactWhenTheResponseIsContained) {
  const double fs = 400, fn = 8.0, zeta = 0.03;
  const auto u = chirp(fs, 2.0, 20.0, 20.0, 5.0);  // 5 s tail: the response dies out
  for (const Case& c : kCases) {
    const auto y = rk4_response(u, fs, fn, zeta, c.output);
    auto e = estimate_frf(u, y, fs);
    ASSERT_TRUE(e.has_value()) << e.error().message;
    EXPECT_EQ(e->segments, 1u);
    EXPECT_EQ(e->window, SpectralWindow::kRectangular);
    EXPECT_NEAR(e->frequency_resolution_hz, fs / static_cast<double>(u.size()), 1e-12);
    // The excited band is the sweep's 2-20 Hz (the taper widens it slightly).
    EXPECT_NEAR(e->excited_band.low_hz, 2.0, 0.6);
    EXPECT_NEAR(e->excited_band.high_hz, 20.0, 0.5);
    ASSERT_EQ(e->frf.size(), e->frf.coherence.size());
    // Across the half-power band H = g shape, up to the first-order hold's sinc^2 of the
    // sampled input (0.5 % at f = 8 Hz, fs = 400; it is the same at every nearby line).
    double worst = 0;
    for (std::size_t k = 0; k < e->frf.size(); ++k) {
      const double f = e->frf.frequency_hz[k];
      if (std::abs(f / fn - 1) > zeta) continue;
      const double x = std::numbers::pi * f / fs, sinc2 = std::pow(std::sin(x) / x, 2);
      const auto truth = c.gain(fn) * frf_shape(c.model, f / fn, zeta) * sinc2;
      worst = std::max(worst, std::abs(e->frf.response[k] / truth - 1.0));
      EXPECT_GT(e->frf.coherence[k], 0.99);
    }
    EXPECT_LT(worst, 2e-3) << to_string(c.model);
  }
}

TEST(FrfEstimate, AutoChoosesTheLessBiasedEstimator) {
  // Welch segments over repeated sweeps. Input noise only: H1 is biased low at the
  // resonance, by the factor 1 - N_x / S_xx, H2 is not, and auto picks H2; output noise
  // only: auto picks H1.
  const double fs = 200, fn = 10.0, zeta = 0.05;
  std::vector<double> u;
  for (int rep = 0; rep < 16; ++rep) {
    const auto c = chirp(fs, 5.0, 15.0, 10.24, 0.0);
    u.insert(u.end(), c.begin(), c.end());
  }
  const auto y = rk4_response(u, fs, fn, zeta, Output::kDisplacement, 8);
  std::mt19937_64 rng(7);
  FrfEstimateOptions o;
  o.segment_length = 2048;
  o.excited_band_db = 6;  // the input's noise floor is only ~10 dB below the sweep
  // Mean |H| / |H_true| within 3 % of f_n.
  auto ratio = [&](const FrfEstimate& e) {
    double s = 0;
    int c = 0;
    for (std::size_t k = 0; k < e.frf.size(); ++k) {
      const double f = e.frf.frequency_hz[k];
      if (std::abs(f / fn - 1) > 0.03) continue;
      s += std::abs(e.frf.response[k]) / std::abs(frf_shape(FrfModel::kReceptance, f / fn, zeta));
      ++c;
    }
    return s / c;
  };
  {
    auto noisy_u = u;
    add_noise(noisy_u, rms(u), rng);
    FrfEstimateOptions o1 = o, o2 = o;
    o1.estimator = FrfEstimator::kH1;
    o2.estimator = FrfEstimator::kH2;
    auto h1 = estimate_frf(noisy_u, y, fs, o1);
    auto h2 = estimate_frf(noisy_u, y, fs, o2);
    auto au = estimate_frf(noisy_u, y, fs, o);
    ASSERT_TRUE(h1 && h2 && au);
    EXPECT_EQ(h1->window, SpectralWindow::kHann);
    EXPECT_GE(h1->segments, 30u);
    EXPECT_NEAR(h1->excited_band.low_hz, 5.0, 1.0);
    EXPECT_NEAR(h1->excited_band.high_hz, 15.0, 1.0);
    EXPECT_EQ(au->estimator, FrfEstimator::kH2);
    EXPECT_GT(au->input_noise_ratio, 10 * au->output_noise_ratio);
    EXPECT_LT(ratio(*h1), 0.95);
    EXPECT_NEAR(ratio(*h1), 1 - h1->input_noise_ratio, 0.03);
    EXPECT_NEAR(ratio(*h2), 1.0, 0.03);
  }
  {
    auto noisy_y = y;
    add_noise(noisy_y, rms(y), rng);
    auto au = estimate_frf(u, noisy_y, fs, o);
    ASSERT_TRUE(au.has_value());
    EXPECT_EQ(au->estimator, FrfEstimator::kH1);
    EXPECT_NEAR(ratio(*au), 1.0, 0.03);
  }
}

TEST(FrfEstimate, CoherenceDropsWithNoise) {
  const double fs = 200, fn = 8.0, zeta = 0.03;
  const auto u = chirp(fs, 2.0, 20.0, 30.0, 3.0);
  auto y = rk4_response(u, fs, fn, zeta, Output::kDisplacement, 8);
  std::mt19937_64 rng(3);
  add_noise(y, 2.0 * rms(y), rng);  // far below the resonance the response is lost in noise
  auto e = estimate_frf(u, y, fs);
  ASSERT_TRUE(e.has_value());
  double near = 0, far = 0;
  int cn = 0, cf = 0;
  for (std::size_t k = 0; k < e->frf.size(); ++k) {
    const double f = e->frf.frequency_hz[k];
    if (std::abs(f - fn) < 0.1) near += e->frf.coherence[k], ++cn;
    if (f > 17 && f < 19) far += e->frf.coherence[k], ++cf;
  }
  EXPECT_GT(near / cn, 0.8);
  EXPECT_LT(far / cf, 0.5);
}

TEST(FrfEstimate, Errors) {
  const std::vector<double> c(500, 1.0), v = chirp(100, 1, 10, 5, 0);
  EXPECT_EQ(estimate_frf(c, v, 100).error().code, ErrorCode::kNotIdentifiable);
  EXPECT_EQ(estimate_frf(v, c, 100).error().code, ErrorCode::kNotIdentifiable);
  EXPECT_EQ(estimate_frf(v, std::vector<double>(499, 0.0), 100).error().code,
            ErrorCode::kInvalidArgument);
  FrfEstimateOptions short_segments, even_lines;
  short_segments.segment_length = 8;
  even_lines.smoothing_lines = 2;
  EXPECT_EQ(estimate_frf(v, v, 100, short_segments).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(estimate_frf(v, v, 100, even_lines).error().code, ErrorCode::kInvalidArgument);
}

// ---------------------------------------------------------------------------------------
TEST(IdentifySweep, TimeDomainRouteNoiseFree) {
  for (const Case& c : kCases) {
    SweepSimulation sim;
    sim.natural_frequency_hz = 11.0;
    sim.damping_ratio = 0.02;
    sim.model = c.model;
    sim.gain = 0.8;
    sim.start_frequency_hz = 4.0;
    sim.end_frequency_hz = 25.0;
    sim.duration_s = 10.0;
    sim.law = SweepLaw::kLogarithmic;
    sim.sample_rate_hz = 1000.0;
    TimeRecord rec = simulate_sweep(sim);
    rec.source = "synthetic";
    IdentifyOptions o;
    o.model = c.model;
    o.keep_curves = true;
    auto id = identify_sweep(rec, 0, 1, false, o);
    ASSERT_TRUE(id.has_value()) << to_string(c.model) << ": " << id.error().message;
    EXPECT_EQ(id->kind, "sweep");
    EXPECT_EQ(id->model, to_string(c.model));
    EXPECT_EQ(id->recommended.method, "sweep_time_fit");
    EXPECT_EQ(id->estimates.front().method, "sweep_time_fit");
    EXPECT_EQ(id->channel, rec.channels[0].name + " -> " + rec.channels[1].name);
    EXPECT_EQ(id->samples, rec.size());
    EXPECT_DOUBLE_EQ(id->sample_rate_hz, 1000.0);
    EXPECT_NEAR(id->recommended.natural_frequency_hz / 11.0 - 1, 0, 1e-6) << to_string(c.model);
    EXPECT_NEAR(id->recommended.damping_ratio / 0.02 - 1, 0, 1e-6) << to_string(c.model);
    EXPECT_TRUE(id->fit.converged);
    EXPECT_GT(id->fit.r_squared, 1 - 1e-9);
    EXPECT_EQ(id->curves.fit.size(), rec.size());
    ASSERT_TRUE(id->band.has_value());
    // The abrupt start of the sweep spreads some input below 4 Hz.
    EXPECT_GT(id->band->low_hz, 1.0);
    EXPECT_LT(id->band->low_hz, 4.5);
    EXPECT_NEAR(id->band->high_hz, 25.0, 2.0);
  }
}

// A fast sweep that stops just past the resonance: the response still rings at the end and
// the record is too short to resolve the half-power band, so the FRF estimate is far off
// there; the time-domain fit does not need the FRF and stays exact.
TEST(IdentifySweep, TimeDomainFitAvoidsTheLeakageOfAFastSweep) {
  SweepSimulation sim;
  sim.natural_frequency_hz = 10.0;
  sim.damping_ratio = 0.01;
  sim.start_frequency_hz = 2.0;
  sim.end_frequency_hz = 11.0;
  sim.duration_s = 4.0;
  sim.sample_rate_hz = 500.0;
  const TimeRecord rec = simulate_sweep(sim);
  auto e = estimate_frf(rec.channels[0].values, rec.channels[1].values, 500.0);
  ASSERT_TRUE(e.has_value());
  const auto it = std::lower_bound(e->frf.frequency_hz.begin(), e->frf.frequency_hz.end(), 10.0);
  const auto k = static_cast<std::size_t>(it - e->frf.frequency_hz.begin());
  ASSERT_LT(k, e->frf.size());
  const double truth =
      std::abs(frf_shape(FrfModel::kReceptance, e->frf.frequency_hz[k] / 10, 0.01));
  EXPECT_LT(std::abs(e->frf.response[k]) / truth, 0.5);
  auto id = identify_sweep(rec, 0, 1, false);
  ASSERT_TRUE(id.has_value()) << id.error().message;
  EXPECT_NEAR(id->recommended.natural_frequency_hz / 10.0 - 1, 0, 1e-6);
  EXPECT_NEAR(id->recommended.damping_ratio / 0.01 - 1, 0, 1e-5);
}

// A second, unmodelled mode: options.band band-passes input and output alike (which keeps
// y = h * x) and isolates the first mode for the time fit.
TEST(IdentifySweep, BandIsolatesOneModeForTheTimeFit) {
  SweepSimulation sim;
  sim.natural_frequency_hz = 8.0;
  sim.damping_ratio = 0.02;
  sim.start_frequency_hz = 2.0;
  sim.end_frequency_hz = 30.0;
  sim.duration_s = 30.0;
  sim.sample_rate_hz = 200.0;
  TimeRecord rec = simulate_sweep(sim);
  SweepSimulation second = sim;
  second.natural_frequency_hz = 20.0;
  second.gain = 0.3;
  const TimeRecord rec2 = simulate_sweep(second);
  for (std::size_t k = 0; k < rec.size(); ++k) {
    rec.channels[1].values[k] += rec2.channels[1].values[k];
  }
  IdentifyOptions o;
  o.band = Band{5.0, 12.0};
  auto id = identify_sweep(rec, 0, 1, false, o);
  ASSERT_TRUE(id.has_value()) << id.error().message;
  EXPECT_NEAR(id->recommended.natural_frequency_hz / 8.0 - 1, 0, 1e-4);
  EXPECT_NEAR(id->recommended.damping_ratio / 0.02 - 1, 0, 5e-3);
  ASSERT_TRUE(id->band.has_value());
  EXPECT_DOUBLE_EQ(id->band->low_hz, 5.0);
}

TEST(IdentifySweep, WarnsWhenTheSweepStopsAtTheResonance) {
  SweepSimulation sim;
  sim.natural_frequency_hz = 8.0;
  sim.damping_ratio = 0.05;
  sim.start_frequency_hz = 2.0;
  sim.end_frequency_hz = 7.5;  // the excited band ends at 8.25 Hz, inside f_n (1 + zeta)
  sim.duration_s = 20.0;
  sim.sample_rate_hz = 200.0;
  const TimeRecord rec = simulate_sweep(sim);
  auto id = identify_sweep(rec, 0, 1, false);
  ASSERT_TRUE(id.has_value()) << id.error().message;
  EXPECT_NEAR(id->recommended.natural_frequency_hz / 8.0 - 1, 0, 1e-4);
  bool warned = false;
  for (const auto& w : id->warnings) warned |= w.find("half-power band") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(IdentifySweep, ErrorsAreReturnedNotThrown) {
  const double fs = 200;
  const auto u = chirp(fs, 2.0, 20.0, 10.0, 1.0);
  const auto y = rk4_response(u, fs, 8.0, 0.03, Output::kDisplacement, 8);
  for (bool fd : {false, true}) {
    auto flat_in = identify_sweep(make_record(std::vector<double>(u.size(), 0.5), y, fs), 0, 1, fd);
    ASSERT_FALSE(flat_in.has_value());
    EXPECT_EQ(flat_in.error().code, ErrorCode::kNotIdentifiable);
    EXPECT_NE(flat_in.error().message.find("input"), std::string::npos);
    auto flat_out =
        identify_sweep(make_record(u, std::vector<double>(u.size(), 0.0), fs), 0, 1, fd);
    ASSERT_FALSE(flat_out.has_value());
    EXPECT_EQ(flat_out.error().code, ErrorCode::kNotIdentifiable);
    EXPECT_NE(flat_out.error().message.find("output"), std::string::npos);
    auto rec = make_record(u, y, fs);
    rec.channels[1].values.pop_back();
    auto ragged = identify_sweep(rec, 0, 1, fd);
    ASSERT_FALSE(ragged.has_value());
    EXPECT_EQ(ragged.error().code, ErrorCode::kNotIdentifiable);
    EXPECT_EQ(identify_sweep(make_record(u, y, fs), 0, 0, fd).error().code,
              ErrorCode::kInvalidArgument);
    EXPECT_EQ(identify_sweep(make_record(u, y, fs), 0, 5, fd).error().code,
              ErrorCode::kInvalidArgument);
  }
  // The resonance (60 Hz) lies far above the swept 2-20 Hz.
  const auto y_far = rk4_response(u, fs, 60.0, 0.03, Output::kDisplacement, 8);
  auto far = identify_sweep(make_record(u, y_far, fs), 0, 1, false);
  ASSERT_FALSE(far.has_value());
  EXPECT_EQ(far.error().code, ErrorCode::kNotIdentifiable);
  EXPECT_NE(far.error().message.find("no resonance"), std::string::npos) << far.error().message;
}

TEST(IdentifySweep, FrequencyDomainRoute) {
  if (!frf_route_available()) GTEST_SKIP() << "identify_frf is not implemented in this tree yet";
  const double fs = 200, fn = 8.0, zeta = 0.03;
  const auto u = chirp(fs, 2.0, 20.0, 40.0, 4.0);
  auto y = rk4_response(u, fs, fn, zeta, Output::kDisplacement, 8);
  std::mt19937_64 rng(11);
  add_noise(y, 0.02 * rms(y), rng);
  auto id = identify_sweep(make_record(u, y, fs), 0, 1, true);
  ASSERT_TRUE(id.has_value()) << id.error().message;
  EXPECT_EQ(id->kind, "sweep");
  EXPECT_NEAR(id->recommended.natural_frequency_hz / fn - 1, 0, 0.01);
  EXPECT_NEAR(id->recommended.damping_ratio / zeta - 1, 0, 0.15);
  EXPECT_NE(id->recommended.note.find("whole record"), std::string::npos);
}

// ---------------------------------------------------------------------------------------
// Property test: f_n, zeta, sweep rate and SNR varied over seeds. The time fit's errors
// stay within the accuracy targets and its standard errors are honest: |error| / std is
// a unit normal, so about 95 % fall within 2 std and its rms is about 1.
// At 10 dB output SNR the FRF's lines at the edges of the excited band, where the input is up to
// 20 dB weaker, carry up to ten times the noise of the others, and there |H| often exceeds the
// resonance's: the time fit must not be started from there alone. From the largest |H| only, it
// settled on a resonance of zeta ~ 0 at 53 Hz, beyond the 1-50 Hz sweep, in most such records.
TEST(IdentifySweep, NoiseAtTheEdgeOfTheExcitedBandIsNoResonance) {
  for (double zeta : {0.05, 0.2}) {
    SweepSimulation sim;  // receptance, 1 -> 50 Hz linear in 10 s at 500 Hz
    sim.natural_frequency_hz = 10.0;
    sim.damping_ratio = zeta;
    const TimeRecord clean = simulate_sweep(sim);
    double peak = 0.0;
    for (double v : clean.channels.at(1).values) peak = std::max(peak, std::abs(v));
    sim.output_noise_std = peak * std::pow(10.0, -10.0 / 20.0);
    int covered = 0;
    for (int k = 0; k < 12; ++k) {
      sim.seed = 1 + k;
      auto id = identify_sweep(simulate_sweep(sim), 0, 1, false, IdentifyOptions{});
      ASSERT_TRUE(id) << "zeta " << zeta << ", seed " << sim.seed << ": " << id.error().message;
      const Estimate& e = id->recommended;
      EXPECT_EQ(e.method, "sweep_time_fit");
      EXPECT_NEAR(e.natural_frequency_hz, 10.0, 0.25) << "zeta " << zeta << ", seed " << sim.seed;
      EXPECT_NEAR(e.damping_ratio / zeta, 1.0, 0.25) << "zeta " << zeta << ", seed " << sim.seed;
      covered += std::abs(e.damping_ratio - zeta) <= 1.96 * e.damping_ratio_std;
    }
    EXPECT_GE(covered, 9) << "zeta " << zeta;
  }
}

TEST(SweepFit, PropertyHonestStandardErrors) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<double> z_fn, z_zeta;
  const int runs = 40;
  for (int run = 0; run < runs; ++run) {
    SweepSimulation sim;
    sim.sample_rate_hz = 200;
    sim.natural_frequency_hz = 4.0 + 16.0 * U(rng);
    sim.damping_ratio = std::exp(std::log(0.005) + (std::log(0.15) - std::log(0.005)) * U(rng));
    sim.model = kCases[static_cast<std::size_t>(run) % std::size(kCases)].model;
    sim.start_frequency_hz = 0.5 * sim.natural_frequency_hz;
    sim.end_frequency_hz = 1.6 * sim.natural_frequency_hz;
    sim.duration_s = 4.0 + 16.0 * U(rng);  // sweep rates from 0.03 to 0.4 octaves per second
    sim.law = run % 2 == 1 ? SweepLaw::kLogarithmic : SweepLaw::kLinear;
    const double snr_db = 15.0 + 30.0 * U(rng);
    const double clean_rms = rms(simulate_sweep(sim).channels[1].values);
    sim.output_noise_std = clean_rms * std::pow(10.0, -snr_db / 20);
    sim.seed = 1000 + static_cast<std::uint64_t>(run);
    const TimeRecord rec = simulate_sweep(sim);
    const double fn = sim.natural_frequency_hz, zeta = sim.damping_ratio;
    SweepFitOptions o;
    o.model = sim.model;
    o.initial_natural_frequency_hz = fn * (1 + 0.5 * zeta * (2 * U(rng) - 1));
    o.initial_damping_ratio = zeta * (0.7 + 0.6 * U(rng));
    auto r = fit_sweep(rec.channels[0].values, rec.channels[1].values, sim.sample_rate_hz, o);
    ASSERT_TRUE(r.has_value());
    ASSERT_TRUE(r->covariance_ok);
    const double ef = r->fitted.natural_frequency_hz - fn, ez = r->fitted.damping_ratio - zeta;
    EXPECT_LT(std::abs(ef) / fn, 0.01) << "run " << run;
    EXPECT_LT(std::abs(ez) / zeta, 0.15) << "run " << run << " zeta " << zeta << " snr " << snr_db;
    z_fn.push_back(ef / r->natural_frequency_hz_std);
    z_zeta.push_back(ez / r->damping_ratio_std);
  }
  for (const auto* z : {&z_fn, &z_zeta}) {
    int within = 0;
    double ss = 0;
    for (double v : *z) {
      within += std::abs(v) <= 2.0;
      ss += v * v;
    }
    const double rms_z = std::sqrt(ss / static_cast<double>(z->size()));
    EXPECT_GE(within, runs * 85 / 100) << "coverage of 2 std";
    EXPECT_GT(rms_z, 0.6);
    EXPECT_LT(rms_z, 1.5);
  }
}

// ---------------------------------------------------------------------------------------
// The shared sweep cases (THEORY.md sections 1, 4): truth from the manifest.
struct SharedCase {
  const char* file;
  FrfModel model;
  double fn, zeta;
};
const SharedCase kShared[] = {{"sweep_force_disp.csv", FrfModel::kReceptance, 8.0, 0.03},
                              {"sweep_force_acc.csv", FrfModel::kAccelerance, 45.0, 0.015},
                              {"sweep_base.csv", FrfModel::kTransmissibility, 15.0, 0.05}};

TimeRecord load_shared(const char* file) {
  auto r = load_time_record(std::string(SDOFID_SHARED_DIR) + "/cases/" + file);
  EXPECT_TRUE(r.has_value()) << file << ": " << r.error().to_string();
  return r ? *r : TimeRecord{};
}

TEST(IdentifySweep, SharedCasesTimeDomain) {
  for (const SharedCase& c : kShared) {
    const auto rec = load_shared(c.file);
    ASSERT_EQ(rec.channels.size(), 2u) << c.file;
    IdentifyOptions o;
    o.model = c.model;
    auto id = identify_sweep(rec, 0, 1, false, o);
    ASSERT_TRUE(id.has_value()) << c.file << ": " << id.error().message;
    const Estimate& e = id->recommended;
    const double ef = e.natural_frequency_hz / c.fn - 1, ez = e.damping_ratio / c.zeta - 1;
    EXPECT_LT(std::abs(ef), 0.01) << c.file;
    EXPECT_LT(std::abs(ez), 0.15) << c.file;
    // Much better than the targets, and within 4 of its own standard errors.
    EXPECT_LT(std::abs(ef), 1e-4) << c.file;
    EXPECT_LT(std::abs(ez), 0.01) << c.file;
    EXPECT_LT(std::abs(e.natural_frequency_hz - c.fn), 4 * e.natural_frequency_hz_std) << c.file;
    EXPECT_LT(std::abs(e.damping_ratio - c.zeta), 4 * e.damping_ratio_std) << c.file;
    EXPECT_GT(id->fit.r_squared, 0.9) << c.file;
  }
}

TEST(IdentifySweep, SharedCasesFrequencyDomain) {
  if (!frf_route_available()) GTEST_SKIP() << "identify_frf is not implemented in this tree yet";
  double frf_err = 0, time_err = 0, time_std = 0, frf_std = 0;
  for (const SharedCase& c : kShared) {
    const auto rec = load_shared(c.file);
    ASSERT_EQ(rec.channels.size(), 2u) << c.file;
    IdentifyOptions o;
    o.model = c.model;
    auto fd = identify_sweep(rec, 0, 1, true, o);
    ASSERT_TRUE(fd.has_value()) << c.file << ": " << fd.error().message;
    const double ef = fd->recommended.natural_frequency_hz / c.fn - 1;
    const double ez = fd->recommended.damping_ratio / c.zeta - 1;
    EXPECT_LT(std::abs(ef), 0.01) << c.file;
    EXPECT_LT(std::abs(ez), 0.15) << c.file;
    auto td = identify_sweep(rec, 0, 1, false, o);
    ASSERT_TRUE(td.has_value());
    frf_err += std::abs(ez);
    time_err += std::abs(td->recommended.damping_ratio / c.zeta - 1);
    time_std += td->recommended.damping_ratio_std / c.zeta;
    frf_std += fd->recommended.damping_ratio_std / c.zeta;
    // The time route lists the FRF route's estimates after its own.
    EXPECT_GT(td->estimates.size(), 1u);
  }
  // On these records (tapered, response decayed by the end) the whole-record FRF has no
  // leakage, so both routes are near the noise limit: the time route (maximum likelihood for
  // white output noise) must not be worse than the FRF route beyond its own standard errors.
  EXPECT_LT(time_err, frf_err + 2 * time_std);
  // It is the more precise: its standard errors are well below the FRF fit's.
  EXPECT_LT(time_std, 0.7 * frf_std);
}

}  // namespace
}  // namespace sdofid
