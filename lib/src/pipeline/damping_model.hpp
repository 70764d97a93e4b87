// Private: which damping model a free decay follows (viscous, Coulomb, amplitude-dependent).
#pragma once

#include "sdofid/estimators/log_decrement.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid::detail {

/// From the decay's same-sign peaks (ld.peak_time_s, ld.peak_value):
/// - Coulomb: the envelope a(t) = B e^{-alpha t} - C (fit_envelope) beats the exponential by an
///   F ratio of tail probability below kEnvelopeP (the likelihood-ratio test of C = 0: B, C and
///   alpha are strongly correlated, so C's own std says little), C > 0, and the linear part makes at least
///   kCoulombShare of the envelope's fall: damping_model kCoulomb, the recommended estimate
///   "coulomb_envelope" (f_n from the peak times, zeta the viscous part alpha / w_n, the friction
///   as the amplitude lost per cycle C / f_d with its std);
/// - else amplitude-dependent: the backbone's slope (fit_backbone) beyond kBackboneSigmas std
///   and a frequency change over the record above kBackboneMinChange: damping_model
///   kAmplitudeDependent, Identification::backbone, the recommended estimate "backbone" (f_n and
///   zeta at zero amplitude).
/// A nonlinear model identified, the kNonlinear suspicion it explains is dropped.
void classify_damping(Identification& id, const LogDecrementResult& ld);

/// The F test of C = 0 (F(1, m - 3) tail below 0.5 %) with C > 0: half the 1 % false-alarm
/// budget of a warning (issue 22 item 6), since only one sign of C counts; measured on
/// exponential envelopes in tests/estimators/backbone_test.cpp (Envelope.FalseAlarmRate...).
/// With a friction share of the fall over kCoulombShare: Coulomb; over kEnvelopeSuspectShare:
/// suspect (kNonlinear), the viscous zeta describing no envelope the record has.
inline constexpr double kEnvelopeP = 0.005;
/// A smaller friction-like share moves zeta by less than its 10 % tolerance (a long record
/// resolves tiny ones): no suspicion for it.
inline constexpr double kEnvelopeSuspectShare = 0.10;
/// Friction explains at least a quarter of the amplitude lost: below, viscous describes it.
inline constexpr double kCoulombShare = 0.25;
/// Slope of f against A^2 beyond 5 std (3e-7 two-sided under a linear oscillator).
inline constexpr double kBackboneSigmas = 5.0;
/// A frequency change over the record below 0.2 % (under half the 0.5 % f_n tolerance of a
/// decay) changes no answer: no backbone for it.
inline constexpr double kBackboneMinChange = 0.002;

}  // namespace sdofid::detail
