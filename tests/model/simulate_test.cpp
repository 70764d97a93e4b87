#include "sdofid/model/simulate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>
#include <string>
#include <vector>

#include "sdofid/model/crlb.hpp"
#include "sdofid/model/oscillator.hpp"

namespace sdofid {
namespace {

const std::vector<double>& response(const TimeRecord& r) {
  return r.channels.back().values;
}

double mean(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double stddev(const std::vector<double>& x) {
  const double m = mean(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

// ---------------------------------------------------------------------------------------------
// Free decays

TEST(SimulateDecay, DisplacementFollowsTheClosedFormsOfEachRegime) {
  const double fn = 4.0, wn = kTwoPi * fn, a = 1.7, phi = 0.4;
  for (double zeta : {0.0, 0.05, 0.5, 1.0, 2.5}) {
    DecaySimulation s;
    s.natural_frequency_hz = fn;
    s.damping_ratio = zeta;
    s.sample_rate_hz = 200.0;
    s.samples = 400;
    s.amplitude = a;
    s.phase_rad = phi;
    const TimeRecord r = simulate_free_decay(s);
    ASSERT_EQ(r.size(), 400u);
    ASSERT_EQ(r.channels.size(), 1u);
    EXPECT_EQ(r.channels[0].name, "disp_m");
    EXPECT_DOUBLE_EQ(r.sample_rate_hz, 200.0);
    // THEORY.md section 2, with crlb.py's amplitude/phase conventions.
    const double d0 = a * std::cos(phi);
    for (std::size_t k = 0; k < r.size(); k += 7) {
      const double t = r.time_s[k];
      EXPECT_DOUBLE_EQ(t, static_cast<double>(k) / 200.0);
      double want;
      if (zeta < 1.0) {  // eq. 60 written as A e^{-alpha t} cos(w_d t + phi)
        const double wd = wn * std::sqrt(1 - zeta * zeta);
        want = a * std::exp(-zeta * wn * t) * std::cos(wd * t + phi);
      } else {
        const double v0 = -a * wn * std::sin(phi);
        if (zeta == 1.0) {  // eq. 45
          want = d0 * std::exp(-wn * t) + (v0 + wn * d0) * t * std::exp(-wn * t);
        } else {  // eq. 64
          const double wb = wn * std::sqrt(zeta * zeta - 1);
          want = std::exp(-zeta * wn * t) *
                 (d0 * std::cosh(wb * t) + (v0 + zeta * wn * d0) / wb * std::sinh(wb * t));
        }
      }
      EXPECT_NEAR(response(r)[k], want, 1e-12 * a) << "zeta " << zeta << " t " << t;
    }
  }
}

TEST(SimulateDecay, VelocityAndAccelerationAreScaledDerivatives) {
  const double fn = 3.0, wn = kTwoPi * fn, a = 0.8, phi = -0.3;
  for (double zeta : {0.02, 0.3, 1.0, 1.8}) {
    DecaySimulation s;
    s.natural_frequency_hz = fn;
    s.damping_ratio = zeta;
    s.sample_rate_hz = 100.0;
    s.samples = 300;
    s.phase_rad = phi;
    s.amplitude = 1.0;
    const TimeRecord x = simulate_free_decay(s);  // unit displacement
    s.amplitude = a;
    s.quantity = Quantity::kVelocity;
    const TimeRecord v = simulate_free_decay(s);
    s.quantity = Quantity::kAcceleration;
    const TimeRecord acc = simulate_free_decay(s);
    EXPECT_EQ(v.channels[0].name, "vel_ms");
    EXPECT_EQ(acc.channels[0].name, "accel_ms2");
    // Derivatives of the displacement from the closed form (d0, v0 of crlb.py's convention).
    const double d0 = std::cos(phi);
    const double v0 =
        zeta < 1 ? -(zeta * wn * std::cos(phi) + wn * std::sqrt(1 - zeta * zeta) * std::sin(phi))
                 : -wn * std::sin(phi);
    const double a0 = -2 * zeta * wn * v0 - wn * wn * d0;  // eq. 38, f = 0
    const double j0 = -2 * zeta * wn * a0 - wn * wn * v0;
    // v(t) = c_v x'(t), acc(t) = c_a x''(t), with x' the free response from (v0, a0).
    const double cv = response(v)[0] / v0, ca = response(acc)[0] / a0;
    for (std::size_t k = 0; k < 300; k += 11) {
      const double t = x.time_s[k];
      EXPECT_NEAR(response(v)[k], cv * free_response(t, fn, zeta, v0, a0), 1e-11 * a * wn);
      EXPECT_NEAR(response(acc)[k], ca * free_response(t, fn, zeta, a0, j0), 1e-11 * a * wn);
    }
    // Scaled so that the record's own amplitude is A in crlb.py's convention.
    for (const TimeRecord* r : {&v, &acc}) {
      const double y0 = response(*r)[0];
      const double y1 = r == &v ? cv * a0 : ca * j0;  // y'(0)
      const double amp =
          zeta < 1 ? std::hypot(y0, (y1 + zeta * wn * y0) / (wn * std::sqrt(1 - zeta * zeta)))
                   : std::hypot(y0, y1 / wn);
      EXPECT_NEAR(amp, a, 1e-12) << zeta;
    }
    if (zeta < 1) {  // each derivative advances the phase by acos(-zeta) and
                     // scales by w_n
      const DecayCrlbInput ci = decay_crlb_input(s);
      EXPECT_NEAR(std::remainder(ci.phase_rad - (phi + 2 * std::acos(-zeta)), kTwoPi), 0.0, 1e-12);
      EXPECT_NEAR(ca, a / (wn * wn), 1e-12 * ca);
    }
  }
}

TEST(SimulateDecay, CrlbInputDescribesTheSameRecord) {
  // decay_crlb_input's (A, phi) in crlb.py's convention reproduce the simulated record.
  for (double zeta : {0.01, 0.4, 1.0, 2.0}) {
    for (Quantity q : {Quantity::kDisplacement, Quantity::kVelocity, Quantity::kAcceleration}) {
      DecaySimulation s;
      s.natural_frequency_hz = 6.0;
      s.damping_ratio = zeta;
      s.sample_rate_hz = 300.0;
      s.samples = 500;
      s.amplitude = 2.0;
      s.phase_rad = 0.9;
      s.quantity = q;
      s.offset = 0.25;
      s.noise_std = 0.01;
      const TimeRecord r = simulate_free_decay(s);
      s.noise_std = 0.0;
      const TimeRecord clean = simulate_free_decay(s);
      const DecayCrlbInput in = decay_crlb_input(s);
      EXPECT_DOUBLE_EQ(in.amplitude, 2.0);
      const double wn = kTwoPi * 6.0;
      const double d0 = in.amplitude * std::cos(in.phase_rad);
      const double v0 =
          zeta < 1 ? -in.amplitude * (zeta * wn * std::cos(in.phase_rad) +
                                      wn * std::sqrt(1 - zeta * zeta) * std::sin(in.phase_rad))
                   : -in.amplitude * wn * std::sin(in.phase_rad);
      for (std::size_t k = 0; k < 500; k += 13) {
        EXPECT_NEAR(response(clean)[k] - 0.25, free_response(r.time_s[k], 6.0, zeta, d0, v0),
                    1e-12);
      }
      s.noise_std = 0.01;
      const CrlbResult b = crlb_free_decay(decay_crlb_input(s));
      EXPECT_TRUE(b.valid) << b.note;
    }
  }
}

TEST(SimulateDecay, NoiseHasTheRequestedStandardDeviation) {
  DecaySimulation s;
  s.samples = 20000;
  s.noise_std = 0.05;
  s.seed = 7;
  const TimeRecord noisy = simulate_free_decay(s);
  s.noise_std = 0.0;
  const TimeRecord clean = simulate_free_decay(s);
  std::vector<double> e(s.samples);
  for (std::size_t k = 0; k < e.size(); ++k) e[k] = response(noisy)[k] - response(clean)[k];
  // Sampling error of a std from 20000 samples is 0.5 %; of the mean 0.05 / sqrt(20000).
  EXPECT_NEAR(stddev(e) / 0.05, 1.0, 0.03);
  EXPECT_NEAR(mean(e), 0.0, 5 * 0.05 / std::sqrt(20000.0));
  // Roughly Gaussian: 4.55 % outside 2 sigma (binomial std 0.15 %).
  std::size_t outside = 0;
  for (double v : e) outside += std::abs(v) > 0.1;
  EXPECT_NEAR(static_cast<double>(outside) / e.size(), 0.0455, 0.006);
}

TEST(SimulateDecay, SameSeedSameRecordOtherSeedAnother) {
  DecaySimulation s;
  s.noise_std = 0.1;
  s.seed = 42;
  s.excitation = ImpactChannel{};
  s.excitation->noise_std = 0.01;
  const TimeRecord a = simulate_free_decay(s), b = simulate_free_decay(s);
  ASSERT_EQ(a.channels.size(), 2u);
  EXPECT_EQ(a.channels[0].values, b.channels[0].values);
  EXPECT_EQ(a.channels[1].values, b.channels[1].values);
  s.seed = 43;
  const TimeRecord c = simulate_free_decay(s);
  EXPECT_NE(a.channels[1].values, c.channels[1].values);
  EXPECT_NE(a.channels[0].values, c.channels[0].values);
  std::size_t equal = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    equal += a.channels[1].values[k] == c.channels[1].values[k];
  EXPECT_LT(equal, 3u);
  // The first deviates of seed 42 are fixed by std::mt19937_64 and Box-Muller, on every platform:
  // compare with the record built from first principles.
  std::mt19937_64 engine(42);
  const double u1 = (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53;
  const double z0 = std::sqrt(-2 * std::log(u1)) * std::cos(kTwoPi * u2);
  s.seed = 42;
  s.excitation.reset();
  const TimeRecord d = simulate_free_decay(s);
  s.noise_std = 0.0;
  EXPECT_NEAR(response(d)[0] - response(simulate_free_decay(s))[0], 0.1 * z0, 1e-15);
}

TEST(SimulateDecay, PretriggerOffsetDriftQuantisationSecondModeImpact) {
  DecaySimulation s;
  s.natural_frequency_hz = 10.0;
  s.damping_ratio = 0.02;
  s.sample_rate_hz = 500.0;
  s.samples = 1000;
  s.pretrigger_samples = 50;
  s.offset = 0.3;
  s.drift_per_s = -0.1;
  s.excitation = ImpactChannel{"hammer_n", 5.0, 4, 0.0, 0.0};
  const TimeRecord r = simulate_free_decay(s);
  ASSERT_EQ(r.size(), 1050u);
  ASSERT_EQ(r.channels.size(), 2u);
  EXPECT_EQ(r.channels[0].name, "hammer_n");
  for (std::size_t k = 0; k < 50; ++k) {
    EXPECT_NEAR(response(r)[k], 0.3 - 0.1 * r.time_s[k], 1e-15);
    EXPECT_EQ(r.channels[0].values[k], 0.0);
  }
  // Released at sample 50 with amplitude 1 and phase 0: y = 1 + offset + drift there.
  EXPECT_NEAR(response(r)[50], 1.0 + 0.3 - 0.1 * 0.1, 1e-12);
  EXPECT_NEAR(r.channels[0].values[51], 5.0 * std::sin(kTwoPi / 2 * 1.5 / 4), 1e-12);
  EXPECT_EQ(r.channels[0].values[54], 0.0);
  // Quantisation: every value on the grid, and the record within half a step of the exact one.
  s.quantization_step = 0.01;
  const TimeRecord q = simulate_free_decay(s);
  for (std::size_t k = 0; k < q.size(); ++k) {
    EXPECT_NEAR(response(q)[k] / 0.01, std::round(response(q)[k] / 0.01), 1e-6);
    EXPECT_LE(std::abs(response(q)[k] - response(r)[k]), 0.005 + 1e-12);
  }
  // A second mode adds its own decay from the release.
  s.quantization_step = 0.0;
  s.second_mode = SecondMode{31.0, 0.01, 0.2, 0.5};
  const TimeRecord m = simulate_free_decay(s);
  const double w2 = kTwoPi * 31.0, wd2 = w2 * std::sqrt(1 - 1e-4);
  for (std::size_t k = 50; k < 1050; k += 37) {
    const double t = (k - 50) / 500.0;
    EXPECT_NEAR(response(m)[k] - response(r)[k],
                0.2 * std::exp(-0.01 * w2 * t) * std::cos(wd2 * t + 0.5), 1e-12);
  }
}

TEST(SimulateDecay, InvalidParametersGiveAnEmptyRecord) {
  DecaySimulation s;
  s.sample_rate_hz = 0.0;
  EXPECT_EQ(simulate_free_decay(s).size(), 0u);
  s = DecaySimulation{};
  s.damping_ratio = -0.1;
  EXPECT_TRUE(simulate_free_decay(s).channels.empty());
  s = DecaySimulation{};
  s.noise_std = std::nan("");
  EXPECT_EQ(simulate_free_decay(s).size(), 0u);
  s = DecaySimulation{};
  s.samples = 0;
  EXPECT_EQ(simulate_free_decay(s).size(), 0u);
}

// ---------------------------------------------------------------------------------------------
// FRF tables

TEST(SimulateFrf, NoiseFreeTableIsGainTimesShape) {
  const std::complex<double> g(2.0, -0.5);
  for (FrfModel m :
       {FrfModel::kReceptance, FrfModel::kMobility, FrfModel::kAccelerance, FrfModel::kBaseRelative,
        FrfModel::kTransmissibility, FrfModel::kEccentricMass, FrfModel::kTransmittedForce,
        FrfModel::kSeismometer, FrfModel::kAccelerometer}) {
    for (LineSpacing sp : {LineSpacing::kUniform, LineSpacing::kLogarithmic}) {
      FrfSimulation s;
      s.natural_frequency_hz = 25.0;
      s.damping_ratio = 0.04;
      s.model = m;
      s.gain = g;
      s.min_frequency_hz = 5.0;
      s.max_frequency_hz = 80.0;
      s.lines = 101;
      s.spacing = sp;
      const FrfRecord r = simulate_frf(s);
      ASSERT_EQ(r.size(), 101u);
      EXPECT_TRUE(r.has_phase);
      EXPECT_TRUE(r.coherence.empty());
      EXPECT_EQ(r.frequency_hz.front(), 5.0);
      EXPECT_EQ(r.frequency_hz.back(), 80.0);
      for (std::size_t j = 0; j < r.size(); ++j) {
        if (j > 0) {
          EXPECT_GT(r.frequency_hz[j], r.frequency_hz[j - 1]);
        }
        const double f =
            sp == LineSpacing::kUniform ? 5.0 + 75.0 * j / 100.0 : 5.0 * std::pow(16.0, j / 100.0);
        EXPECT_NEAR(r.frequency_hz[j], f, 1e-12 * f);
        const std::complex<double> want = g * frf_shape(m, r.frequency_hz[j] / 25.0, 0.04);
        EXPECT_LE(std::abs(r.response[j] - want), 1e-14 * std::abs(want)) << to_string(m);
      }
    }
  }
}

TEST(SimulateFrf, NoiseIsCircularWithTotalVariance) {
  FrfSimulation s;
  s.lines = 20000;
  s.noise_std = 0.2;
  s.seed = 3;
  s.coherence = true;
  const FrfRecord noisy = simulate_frf(s);
  s.noise_std = 0.0;
  const FrfRecord clean = simulate_frf(s);
  std::vector<double> re, im;
  double total = 0.0, cross = 0.0;
  for (std::size_t j = 0; j < noisy.size(); ++j) {
    const std::complex<double> e = noisy.response[j] - clean.response[j];
    re.push_back(e.real());
    im.push_back(e.imag());
    total += std::norm(e);
    cross += e.real() * e.imag();
  }
  // crlb.py sigma_is="total": E|E|^2 = sigma^2, each part sigma / sqrt(2), uncorrelated.
  EXPECT_NEAR(std::sqrt(total / noisy.size()) / 0.2, 1.0, 0.02);
  EXPECT_NEAR(stddev(re) / (0.2 / std::sqrt(2.0)), 1.0, 0.03);
  EXPECT_NEAR(stddev(im) / (0.2 / std::sqrt(2.0)), 1.0, 0.03);
  EXPECT_NEAR(cross / noisy.size() / 0.02, 0.0, 0.05);
  // Coherence gamma^2 = |H|^2 / (|H|^2 + sigma^2), in [0, 1], highest at resonance.
  ASSERT_EQ(noisy.coherence.size(), noisy.size());
  for (std::size_t j = 0; j < noisy.size(); j += 97) {
    const double p = std::norm(clean.response[j]);
    EXPECT_NEAR(noisy.coherence[j], p / (p + 0.04), 1e-14);
  }
  // Reproducible, and another seed differs.
  s.noise_std = 0.2;
  EXPECT_EQ(simulate_frf(s).response, noisy.response);
  s.seed = 4;
  EXPECT_NE(simulate_frf(s).response, noisy.response);
  // The CRLB input of the same table: complex gain unknown, total noise.
  const FrfCrlbInput in = frf_crlb_input(s);
  EXPECT_EQ(in.frequencies_hz, noisy.frequency_hz);
  EXPECT_EQ(in.noise_is, FrfNoise::kTotal);
  EXPECT_EQ(in.gain_treatment, FrfGain::kUnknownComplex);
  EXPECT_TRUE(crlb_frf(in).valid);
}

TEST(SimulateFrf, GivenLinesAndInvalidParameters) {
  FrfSimulation s;
  s.frequencies_hz = {1.0, 2.0, 4.0, 8.0};
  EXPECT_EQ(simulate_frf(s).frequency_hz, s.frequencies_hz);
  s.frequencies_hz = {1.0, 3.0, 2.0};
  EXPECT_EQ(simulate_frf(s).size(), 0u);
  s = FrfSimulation{};
  s.min_frequency_hz = 0.0;
  EXPECT_EQ(simulate_frf(s).size(), 200u);
  s.spacing = LineSpacing::kLogarithmic;
  EXPECT_EQ(simulate_frf(s).size(), 0u);
  s = FrfSimulation{};
  s.natural_frequency_hz = -1.0;
  EXPECT_EQ(simulate_frf(s).size(), 0u);
}

// ---------------------------------------------------------------------------------------------
// Swept sines

TEST(SimulateSweep, ConstantFrequencyMatchesTheExactSolution) {
  // f0 = f1: u = A sin(w t) from rest; exact q = steady state + free response cancelling it.
  SweepSimulation s;
  s.natural_frequency_hz = 8.0;
  s.damping_ratio = 0.03;
  s.gain = 1e-3;
  s.start_frequency_hz = s.end_frequency_hz = 6.5;
  s.duration_s = 4.0;
  s.sample_rate_hz = 200.0;
  s.input_amplitude = 2.0;
  const TimeRecord r = simulate_sweep(s);
  ASSERT_EQ(r.size(), 800u);
  ASSERT_EQ(r.channels.size(), 2u);
  EXPECT_EQ(r.channels[0].name, "force_n");
  EXPECT_EQ(r.channels[1].name, "disp_m");
  const double w = kTwoPi * 6.5;
  const std::complex<double> y = 2.0 * 1e-3 * frf_shape(FrfModel::kReceptance, 6.5 / 8.0, 0.03);
  const auto ss = [&](double t) { return std::imag(y * std::polar(1.0, w * t)); };
  const double d0 = -ss(0.0), v0 = -std::imag(y * std::complex<double>(0.0, w));
  double worst = 0.0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const double t = r.time_s[k];
    EXPECT_NEAR(r.channels[0].values[k], 2.0 * std::sin(w * t), 1e-12);
    const double exact = ss(t) + free_response(t, 8.0, 0.03, d0, v0);
    worst = std::max(worst, std::abs(r.channels[1].values[k] - exact));
  }
  EXPECT_LT(worst,
            1e-7 * std::abs(y));  // RK4, 16 steps per sample: error ~ (w h)^4
}

// Least-squares complex amplitude Y of y ~ Im(Y e^{i theta(t)}) over samples [k0, k1).
std::complex<double> local_amplitude(const SweepSimulation& s, const TimeRecord& r, std::size_t k0,
                                     std::size_t k1) {
  double ss = 0, sc = 0, cc = 0, ys = 0, yc = 0;
  for (std::size_t k = k0; k < k1; ++k) {
    const double th = sweep_phase_rad(s, r.time_s[k]);
    const double sn = std::sin(th), cs = std::cos(th), y = r.channels[1].values[k];
    ss += sn * sn;
    sc += sn * cs;
    cc += cs * cs;
    ys += y * sn;
    yc += y * cs;
  }
  const double det = ss * cc - sc * sc;
  const double a = (ys * cc - yc * sc) / det, b = (yc * ss - ys * sc) / det;
  return {a, b};  // y = a sin + b cos = Im((a + i b) e^{i theta})
}

TEST(SimulateSweep, SlowSweepFollowsTheSteadyStateFrf) {
  // 0.025 Hz/s through a 2 Hz wide resonance (zeta = 0.1, f_n = 10 Hz): quasi-stationary. The local
  // complex amplitude over +-1 s must equal input_amplitude * gain * H(f(t)) within 1 % (measured:
  // at most 0.45 %, at resonance, from the lag of the response behind the sweep; 0.8 % at twice the
  // rate).
  for (FrfModel m :
       {FrfModel::kReceptance, FrfModel::kMobility, FrfModel::kAccelerance, FrfModel::kBaseRelative,
        FrfModel::kTransmissibility, FrfModel::kEccentricMass, FrfModel::kTransmittedForce,
        FrfModel::kSeismometer, FrfModel::kAccelerometer}) {
    SweepSimulation s;
    s.natural_frequency_hz = 10.0;
    s.damping_ratio = 0.1;
    s.model = m;
    s.gain = 0.5;
    s.start_frequency_hz = 6.0;
    s.end_frequency_hz = 16.0;
    s.duration_s = 400.0;
    s.sample_rate_hz = 100.0;
    s.input_amplitude = 3.0;
    s.law = m == FrfModel::kAccelerance ? SweepLaw::kLogarithmic : SweepLaw::kLinear;
    const TimeRecord r = simulate_sweep(s);
    ASSERT_EQ(r.size(), 40000u);
    for (double fc : {7.0, 9.0, 10.0, 11.0, 15.0}) {
      // time at which f(t) = fc
      const double tc = s.law == SweepLaw::kLinear
                            ? (fc - 6.0) / 10.0 * 400.0
                            : std::log(fc / 6.0) / std::log(16.0 / 6.0) * 400.0;
      ASSERT_NEAR(sweep_frequency_hz(s, tc), fc, 1e-9);
      const auto kc = static_cast<std::size_t>(tc * 100.0);
      const std::complex<double> got = local_amplitude(s, r, kc - 100, kc + 100);
      const std::complex<double> want = 3.0 * 0.5 * frf_shape(m, fc / 10.0, 0.1);
      EXPECT_LT(std::abs(got - want), 0.01 * std::abs(want))
          << to_string(m) << " at " << fc << " Hz: " << got << " vs " << want;
    }
  }
}

TEST(SimulateSweep, PhaseLawsNoiseAndSeeds) {
  SweepSimulation s;
  s.start_frequency_hz = 2.0;
  s.end_frequency_hz = 50.0;
  s.duration_s = 10.0;
  for (SweepLaw law : {SweepLaw::kLinear, SweepLaw::kLogarithmic}) {
    s.law = law;
    EXPECT_EQ(sweep_phase_rad(s, 0.0), 0.0);
    EXPECT_NEAR(sweep_frequency_hz(s, 0.0), 2.0, 1e-12);
    EXPECT_NEAR(sweep_frequency_hz(s, 10.0), 50.0, 1e-9);
    for (double t : {0.5, 3.0, 9.0}) {  // theta' = 2 pi f
      const double h = 1e-5;
      EXPECT_NEAR((sweep_phase_rad(s, t + h) - sweep_phase_rad(s, t - h)) / (2 * h),
                  kTwoPi * sweep_frequency_hz(s, t), 1e-5 * kTwoPi * 50.0);
    }
  }
  s.input_noise_std = 0.01;
  s.output_noise_std = 0.002;
  s.seed = 11;
  const TimeRecord a = simulate_sweep(s);
  EXPECT_EQ(a.size(), 5000u);
  EXPECT_EQ(a.channels[1].values, simulate_sweep(s).channels[1].values);
  SweepSimulation clean = s;
  clean.input_noise_std = clean.output_noise_std = 0.0;
  const TimeRecord c = simulate_sweep(clean);
  std::vector<double> ei, eo;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ei.push_back(a.channels[0].values[k] - c.channels[0].values[k]);
    eo.push_back(a.channels[1].values[k] - c.channels[1].values[k]);
  }
  EXPECT_NEAR(stddev(ei) / 0.01, 1.0, 0.06);
  EXPECT_NEAR(stddev(eo) / 0.002, 1.0, 0.06);
  s.seed = 12;
  EXPECT_NE(a.channels[0].values, simulate_sweep(s).channels[0].values);
  s.duration_s = 0.0;
  EXPECT_EQ(simulate_sweep(s).size(), 0u);
}

}  // namespace
}  // namespace sdofid
