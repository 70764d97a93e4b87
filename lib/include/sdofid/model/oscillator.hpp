#pragma once

#include <limits>

#include <complex>
#include <optional>
#include <string_view>

namespace sdofid {

inline constexpr double kTwoPi = 6.283185307179586476925286766559;

/// Damped natural frequency f_d = f_n sqrt(1 - zeta^2) (THEORY.md section 1, eq. 47);
/// 0 for zeta >= 1.
[[nodiscard]] double damped_frequency_hz(double natural_frequency_hz, double damping_ratio) noexcept;

/// Exact damping ratio from the logarithmic decrement,
/// zeta = delta / sqrt(4 pi^2 + delta^2) (THEORY.md section 3).
[[nodiscard]] double damping_ratio_from_log_decrement(double delta) noexcept;

/// Logarithmic decrement delta = 2 pi zeta / sqrt(1 - zeta^2) (THEORY.md section 3), zeta < 1.
[[nodiscard]] double log_decrement_from_damping_ratio(double damping_ratio) noexcept;

/// Stiffness and viscous damping coefficient from a known mass (THEORY.md section 1):
/// k = m w_n^2, c = 2 zeta sqrt(k m).
struct PhysicalParameters {
  double stiffness_n_per_m = 0.0;
  double damping_n_s_per_m = 0.0;
  double critical_damping_n_s_per_m = 0.0;  ///< c_c = 2 sqrt(m k) (eq. 29)
  /// Standard errors of k and c propagated from those of f_n and zeta by the delta method
  /// (first-order Taylor, the mass exact, the f_n-zeta correlation neglected):
  ///   k = m (2 pi f_n)^2          ->  s_k = 2 k s_f / f_n
  ///   c = 4 pi m zeta f_n         ->  s_c = 4 pi m sqrt(f_n^2 s_zeta^2 + zeta^2 s_f^2)
  /// NaN when a standard error of f_n or zeta is unknown (NaN).
  double stiffness_std_n_per_m = std::numeric_limits<double>::quiet_NaN();
  double damping_std_n_s_per_m = std::numeric_limits<double>::quiet_NaN();
};
[[nodiscard]] PhysicalParameters physical_parameters(double mass_kg, double natural_frequency_hz,
                                                     double damping_ratio) noexcept;
/// physical_parameters with the standard errors of k and c (PhysicalParameters, delta method)
/// from the standard errors of f_n and zeta.
[[nodiscard]] PhysicalParameters physical_parameters(double mass_kg, double natural_frequency_hz,
                                                     double damping_ratio,
                                                     double natural_frequency_hz_std,
                                                     double damping_ratio_std) noexcept;

/// The two basis functions of the free response, valid for every zeta >= 0
/// (THEORY.md section 2, eqs. 45, 60, 64), and their derivatives:
///
///     EC(t) = exp(-zeta w_n t) C(t),  C = cos(w_d t)        | cosh(wbar t) | 1
///     ES(t) = exp(-zeta w_n t) S(t),  S = sin(w_d t) / w_d  | sinh(wbar t) / wbar | t
///
/// for zeta < 1 | zeta > 1 | zeta = 1. C and S are entire functions of
/// q = w_n^2 (1 - zeta^2), so one formula covers every regime without a jump at
/// zeta = 1, and x(t) = d0 EC(t) + (v0 + zeta w_n d0) ES(t).
struct FreeBasis {
  double ec = 0.0, es = 0.0;
  double dec_dwn = 0.0, dec_dzeta = 0.0;  ///< d EC / d w_n, d EC / d zeta
  double des_dwn = 0.0, des_dzeta = 0.0;  ///< d ES / d w_n, d ES / d zeta
};
[[nodiscard]] FreeBasis free_basis(double time_s, double omega_n_rad_s, double damping_ratio) noexcept;

/// Free response x(t) from x(0) = d0, x'(0) = v0 (THEORY.md section 2).
[[nodiscard]] double free_response(double time_s, double natural_frequency_hz, double damping_ratio,
                                   double d0, double v0) noexcept;

/// FRF shapes of THEORY.md section 4, as functions of Omega = w / w_n, with D = 1 - Omega^2 + i 2 zeta Omega.
enum class FrfModel {
  kReceptance,        ///< 1 / D                       (eqs. 85, 89)
  kMobility,          ///< i Omega / D                 (Table 1)
  kAccelerance,       ///< -Omega^2 / D
  kBaseRelative,      ///< Omega^2 / D                 (eq. 97)
  kTransmissibility,  ///< (1 + i 2 zeta Omega) / D    (eq. 99)
  kEccentricMass,     ///< Omega^2 / D                 (eq. 102, mu absorbed in the gain)
  kTransmittedForce,  ///< Omega^2 (1 + i 2 zeta Omega) / D  (eq. 104)
  kSeismometer,       ///< Omega^2 / D                 (eq. 110, kappa absorbed in the gain)
  kAccelerometer,     ///< 1 / D                       (eq. 111, kappa / w_n^2 absorbed)
};

/// The dimensionless shape H(Omega; zeta) of `model` (THEORY.md section 4).
[[nodiscard]] std::complex<double> frf_shape(FrfModel model, double omega_ratio,
                                             double damping_ratio) noexcept;

/// The exponent p of the Omega^p that the numerator of `model`'s shape tends to at low
/// frequency (THEORY.md section 4): 0 for receptance, accelerometer and transmissibility, 1 for
/// mobility, 2 for accelerance, base-relative, eccentric-mass, seismometer and transmitted force.
/// |H| / Omega^p -> 1 as Omega -> 0, and residual terms in Omega^p carry the FRF's own units.
[[nodiscard]] int numerator_power(FrfModel model) noexcept;

/// "receptance", "mobility", "accelerance", "base-relative", "transmissibility",
/// "eccentric-mass", "transmitted-force", "seismometer", "accelerometer"
/// ('_' accepted for '-').
[[nodiscard]] std::optional<FrfModel> parse_frf_model(std::string_view name) noexcept;
[[nodiscard]] std::string_view to_string(FrfModel model) noexcept;

/// Where the FRF shape an identification used came from.
enum class ModelSource {
  kDefault,    ///< nothing said (a sweep's force input: receptance)
  kOption,     ///< given by the user (--model, IdentifyOptions::model)
  kNames,      ///< stated by the table's column names or units
  kHeader,     ///< stated by the UFF58 header (data types, units labels, function type)
  kCriterion,  ///< chosen by an information criterion (BIC) among the shapes
};

/// "default", "option", "names", "header", "criterion".
[[nodiscard]] std::string_view to_string(ModelSource source) noexcept;

}  // namespace sdofid
