// Nonlinear decays: the envelope's shape (viscous, Coulomb) and the backbone (frequency and
// damping against amplitude) from the half-cycle peaks (THEORY.md section 3: a decrement that
// changes with amplitude means non-viscous damping).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "sdofid/dsp/peaks.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid {

/// The envelope of the peak magnitudes a_k at t_k (t from the first peak):
///     a(t) = B exp(-alpha t) - C     (viscous alpha = zeta w_n, Coulomb C >= 0),
/// the free decay of an oscillator with viscous and dry friction between its sticking points
/// (da/dt = -alpha a - c with c = alpha C: a dry friction force F drops the displacement amplitude by
/// 4 F / k a cycle, C = 4 (F / k) f at alpha = 0). Fitted by least squares in a (the noise on a
/// peak is the record's, not proportional to it), alpha by a scan and golden section with B and
/// C linear, against the pure exponential (C = 0).
struct EnvelopeFit {
  double alpha_per_s = kNaN, alpha_per_s_std = kNaN;  ///< viscous decay rate zeta w_n
  double coulomb_per_s = kNaN, coulomb_per_s_std = kNaN;  ///< friction rate c = alpha C, units / s
  double rss_exponential = kNaN, rss_mixed = kNaN;
  double f_ratio = kNaN;  ///< (RSS_exp - RSS_mixed) / (RSS_mixed / (m - 3))
  double p_value = kNaN;  ///< P(F(1, m - 3) > f_ratio): the ratio's tail under exponential
  std::size_t peaks = 0;
  bool valid = false;
};

/// Upper tail P(F > f) of Fisher's F(1, dof) distribution, f >= 0: F(1, nu) is the square of
/// Student's t(nu), so P = 1 - A(sqrt f | nu), with A(t | nu) = P(|T| <= t) in the closed form
/// for integer nu (Abramowitz & Stegun 26.7.3-4; theta = atan(t / sqrt(nu))):
///   nu odd:  A = (2/pi) [theta + sin theta (cos theta + 2/3 cos^3 theta + ... +
///            (2 4 ... (nu-3)) / (1 3 ... (nu-2)) cos^(nu-2) theta)]   (nu = 1: 2 theta / pi);
///   nu even: A = sin theta [1 + 1/2 cos^2 theta + 1 3 / (2 4) cos^4 theta + ... +
///            (1 3 ... (nu-3)) / (2 4 ... (nu-2)) cos^(nu-2) theta].
/// NaN for dof = 0 or f NaN.
[[nodiscard]] double f1_upper_tail(double f, std::size_t dof) noexcept;

/// Fits EnvelopeFit to peak times and magnitudes (at least 6 peaks; otherwise valid = false).
[[nodiscard]] EnvelopeFit fit_envelope(std::span<const double> time_s,
                                       std::span<const double> magnitude);

/// Frequency and damping against amplitude from groups of kBackboneCycles cycles of same-sign
/// peaks: per group, f_d from the regression of peak time on cycle number, zeta from that of
/// ln(peak) (THEORY.md section 3, eq. 70), amplitude the groups' geometric mean peak, each with
/// its standard error. Then weighted regressions f_d = f0 + b A^2 and zeta = z0 + c A^2 (the
/// first terms of a smooth even backbone), std widened by sqrt(chi^2 / dof) when > 1.
struct BackboneFit {
  std::vector<BackbonePoint> points;
  double frequency0_hz = kNaN, frequency0_hz_std = kNaN;  ///< f_d at zero amplitude
  double slope_hz = kNaN, slope_hz_std = kNaN;            ///< b: Hz per amplitude^2
  double zeta0 = kNaN, zeta0_std = kNaN;                  ///< zeta at zero amplitude
  double relative_change = 0.0;  ///< |b| A_max^2 / f0: the frequency change over the record
  bool valid = false;            ///< at least 4 groups
};

[[nodiscard]] BackboneFit fit_backbone(std::span<const double> time_s,
                                       std::span<const double> magnitude);

inline constexpr std::size_t kBackboneCycles = 4;  ///< cycles per group: 5 peaks, 3 dof each

}  // namespace sdofid
