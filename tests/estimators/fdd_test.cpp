#include "sdofid/estimators/fdd.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <span>
#include <vector>

#include "sdofid/dsp/welch.hpp"
#include "sdofid/model/simulate.hpp"

namespace sdofid {
namespace {

// Two modes seen by three channels (a seeded record of simulate_ambient); the record holds
// `correlation_times` 1 / (zeta w_n) of the first (lighter-band) mode.
AmbientSimulation two_modes(double correlation_times, std::uint64_t seed, Quantity q) {
  AmbientSimulation s;
  s.modes = {{10.0, 0.02, {1.0, 0.6, -0.5}}, {27.0, 0.015, {0.4, -0.7, 0.8}}};
  s.sample_rate_hz = 100.0;
  s.quantity = q;
  s.noise_relative = 0.02;
  s.seed = seed;
  s.samples = static_cast<std::size_t>(correlation_times / (0.02 * 2.0 * std::numbers::pi * 10.0) * 100.0);
  return s;
}

struct Analysis {
  CrossSpectralMatrix g;
  FddResult fdd;
  std::vector<EfddMode> modes;
};

Analysis analyse(const TimeRecord& rec, const EfddOptions& eo = {}) {
  std::vector<std::span<const double>> x;
  for (const auto& c : rec.channels) x.emplace_back(c.values);
  Analysis a;
  const double narrowest = 2.0 * 0.02 * 10.0;  // the record's narrowest half-power band
  a.g = cross_spectral_matrix(x, rec.sample_rate_hz,
                              {fdd_segment_length(rec.size(), rec.sample_rate_hz, narrowest)});
  FddOptions fo;
  fo.last_line = static_cast<std::size_t>(0.45 * rec.sample_rate_hz / a.g.resolution_hz);
  a.fdd = frequency_domain_decomposition(a.g, fo);
  a.modes = efdd_modes(a.fdd, a.g.resolution_hz, a.g.dof, eo);
  return a;
}

// The fitted EFDD mode nearest f, or nullptr.
const EfddMode* nearest(const std::vector<EfddMode>& modes, double f) {
  const EfddMode* best = nullptr;
  for (const auto& m : modes) {
    if (m.fitted && (!best || std::abs(m.natural_frequency_hz - f) < std::abs(best->natural_frequency_hz - f))) best = &m;
  }
  return best;
}

std::vector<std::complex<double>> shape_of(const AmbientMode& m) {
  return {m.shape.begin(), m.shape.end()};
}

TEST(Fdd, ModalAssuranceOfShapes) {
  const std::vector<std::complex<double>> a{1.0, 2.0, -1.0}, b{-2.0, -4.0, 2.0}, c{2.0, -1.0, 0.0};
  EXPECT_NEAR(modal_assurance(a, b), 1.0, 1e-12);  // the same shape, scaled
  EXPECT_NEAR(modal_assurance(a, c), 0.0, 1e-12);  // orthogonal
  EXPECT_EQ(modal_assurance(a, {0.0, 0.0, 0.0}), 0.0);
}

// The peaks of the first singular value are the two modes, exactly two, with their shapes
// (MAC > 0.99 against the simulated shapes) and bells that hold each mode's half-power band.
TEST(Fdd, PeaksAreTheModesWithTheirShapes) {
  const auto s = two_modes(1000.0, 11, Quantity::kDisplacement);
  const Analysis a = analyse(simulate_ambient(s));
  ASSERT_EQ(a.fdd.peaks.size(), 2u);
  for (const AmbientMode& t : s.modes) {
    const FddPeak* p = nullptr;
    for (const auto& q : a.fdd.peaks) {
      if (std::abs(q.frequency_hz - t.natural_frequency_hz) < 0.2) p = &q;
    }
    ASSERT_NE(p, nullptr) << t.natural_frequency_hz;
    EXPECT_GT(modal_assurance(p->shape, shape_of(t)), 0.99);
    const double half = t.damping_ratio * t.natural_frequency_hz;
    EXPECT_LT(a.fdd.frequency_hz[p->bell_first], t.natural_frequency_hz - half);
    EXPECT_GT(a.fdd.frequency_hz[p->bell_last], t.natural_frequency_hz + half);
  }
}

// A seeded Monte Carlo of EFDD over records of 300 and 1000 correlation times (displacement
// and velocity alternately): per mode, the bias of zeta within 5 % (the resolution bias is
// about 1 %), f_n within 0.2 %; the reported standard errors match the scatter: rms of
// (estimate - truth) / std in [0.75, 1.3] and at least 88 % inside 2 std.
TEST(Fdd, EfddStandardErrorsMatchTheScatter) {
  constexpr int kRecords = 60;
  for (double alpha : {300.0, 1000.0}) {
    for (std::size_t mode = 0; mode < 2; ++mode) {
      double zf2 = 0.0, zz2 = 0.0, inside_f = 0.0, inside_z = 0.0, bias_z = 0.0, bias_f = 0.0;
      int n = 0;
      for (int k = 0; k < kRecords; ++k) {
        const auto s = two_modes(alpha, static_cast<std::uint64_t>(500 + k),
                                 k % 2 ? Quantity::kVelocity : Quantity::kDisplacement);
        const AmbientMode& t = s.modes[mode];
        EfddOptions eo;
        eo.numerator_power = k % 2;  // as identify_ambient passes the channels' quantity
        const Analysis a = analyse(simulate_ambient(s), eo);
        const EfddMode* e = nearest(a.modes, t.natural_frequency_hz);
        ASSERT_NE(e, nullptr);
        ASSERT_LT(std::abs(e->natural_frequency_hz / t.natural_frequency_hz - 1.0), 0.01);
        const double zf = (e->natural_frequency_hz - t.natural_frequency_hz) / e->natural_frequency_hz_std;
        const double zz = (e->damping_ratio - t.damping_ratio) / e->damping_ratio_std;
        zf2 += zf * zf;
        zz2 += zz * zz;
        inside_f += std::abs(zf) < 2.0;
        inside_z += std::abs(zz) < 2.0;
        bias_z += e->damping_ratio / t.damping_ratio - 1.0;
        bias_f += e->natural_frequency_hz / t.natural_frequency_hz - 1.0;
        ++n;
      }
      const double rn = 1.0 / n;
      std::printf("alpha %4.0f mode %zu: bias zeta %+.3f f_n %+.5f, rms z f_n %.2f zeta %.2f, inside 2 std %.2f %.2f\n",
                  alpha, mode, bias_z * rn, bias_f * rn, std::sqrt(zf2 * rn), std::sqrt(zz2 * rn),
                  inside_f * rn, inside_z * rn);
      EXPECT_LT(std::abs(bias_z * rn), 0.05) << alpha << " " << mode;
      EXPECT_LT(std::abs(bias_f * rn), 0.002) << alpha << " " << mode;
      for (double rms : {std::sqrt(zf2 * rn), std::sqrt(zz2 * rn)}) {
        EXPECT_GT(rms, 0.75) << alpha << " " << mode;
        EXPECT_LT(rms, 1.3) << alpha << " " << mode;
      }
      EXPECT_GE(inside_f * rn, 0.88) << alpha << " " << mode;
      EXPECT_GE(inside_z * rn, 0.88) << alpha << " " << mode;
    }
  }
}

// A harmonic line (a tone at 17 Hz, between the modes) is a peak whose bell is too narrow to
// fit: it is not fitted, and it is isolated (named by identify_ambient as a sharp line).
TEST(Fdd, HarmonicLineIsNotAMode) {
  auto s = two_modes(600.0, 3, Quantity::kDisplacement);
  s.tones = {{17.0, 0.5}};
  const Analysis a = analyse(simulate_ambient(s));
  bool tone = false;
  for (std::size_t i = 0; i < a.modes.size(); ++i) {
    if (std::abs(a.fdd.peaks[i].frequency_hz - 17.0) < 0.1) {
      tone = true;
      EXPECT_FALSE(a.modes[i].fitted);
      EXPECT_TRUE(a.modes[i].isolated);
    }
  }
  EXPECT_TRUE(tone);
  EXPECT_NE(nearest(a.modes, 10.0), nullptr);
  EXPECT_NE(nearest(a.modes, 27.0), nullptr);
}

TEST(Fdd, SegmentLengthRule) {
  // 16 lines in the half-power band when the record allows: 16 fs / (2 zeta f_n) = 4000 -> a
  // fast length at most that; else an eighth of the record.
  EXPECT_EQ(fdd_segment_length(1000000, 100.0, 0.4), fast_fft_length_at_most(4000));
  EXPECT_EQ(fdd_segment_length(16000, 100.0, 0.4), fast_fft_length_at_most(2000));
  EXPECT_EQ(fdd_segment_length(100, 100.0, 0.4), 64u);
}

}  // namespace
}  // namespace sdofid
