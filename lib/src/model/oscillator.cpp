#include "sdofid/model/oscillator.hpp"

#include <array>
#include <cmath>
#include <string>

namespace sdofid {

double damped_frequency_hz(double natural_frequency_hz, double damping_ratio) noexcept {
  if (damping_ratio >= 1.0) return 0.0;
  return natural_frequency_hz * std::sqrt(1.0 - damping_ratio * damping_ratio);
}

double damping_ratio_from_log_decrement(double delta) noexcept {
  return delta / std::sqrt(kTwoPi * kTwoPi + delta * delta);
}

double log_decrement_from_damping_ratio(double damping_ratio) noexcept {
  return kTwoPi * damping_ratio / std::sqrt(1.0 - damping_ratio * damping_ratio);
}

PhysicalParameters physical_parameters(double mass_kg, double natural_frequency_hz,
                                       double damping_ratio) noexcept {
  const double wn = kTwoPi * natural_frequency_hz;
  PhysicalParameters p;
  p.stiffness_n_per_m = mass_kg * wn * wn;
  p.critical_damping_n_s_per_m = 2.0 * std::sqrt(mass_kg * p.stiffness_n_per_m);
  p.damping_n_s_per_m = damping_ratio * p.critical_damping_n_s_per_m;
  return p;
}

PhysicalParameters physical_parameters(double mass_kg, double natural_frequency_hz,
                                       double damping_ratio, double natural_frequency_hz_std,
                                       double damping_ratio_std) noexcept {
  PhysicalParameters p = physical_parameters(mass_kg, natural_frequency_hz, damping_ratio);
  const double f = natural_frequency_hz, z = damping_ratio;
  const double sf = natural_frequency_hz_std, sz = damping_ratio_std;
  // Delta method (PhysicalParameters): dk/df = 2 k / f; dc/df = 4 pi m zeta, dc/dzeta = 4 pi m f.
  p.stiffness_std_n_per_m = 2.0 * p.stiffness_n_per_m * sf / f;
  p.damping_std_n_s_per_m = 2.0 * kTwoPi * mass_kg * std::hypot(f * sz, z * sf);
  return p;
}

namespace {

// 1/(2k)! and 1/(2k+1)! for the power series of C and S near q t^2 = 0.
constexpr int kSeriesTerms = 20;
constexpr std::array<double, kSeriesTerms> make_inverse_factorials(int offset) {
  std::array<double, kSeriesTerms> out{};
  double f = 1.0;
  int n = 0;
  for (int k = 0; k < kSeriesTerms; ++k) {
    const int target = 2 * k + offset;
    while (n < target) {
      ++n;
      f *= n;
    }
    out[static_cast<std::size_t>(k)] = 1.0 / f;
  }
  return out;
}
constexpr auto kInvFactEven = make_inverse_factorials(0);
constexpr auto kInvFactOdd = make_inverse_factorials(1);

}  // namespace

FreeBasis free_basis(double t, double wn, double zeta) noexcept {
  const double alpha = zeta * wn;
  const double q = wn * wn * (1.0 - zeta * zeta);
  const double q_wn = 2.0 * wn * (1.0 - zeta * zeta);
  const double q_zeta = -2.0 * wn * wn * zeta;
  const double z = q * t * t;

  double ec = 0.0, es = 0.0, ec_q = 0.0, es_q = 0.0;  // ec_q = E dC/dq, es_q = E dS/dq
  if (std::abs(z) < 1.0) {
    // C = sum (-z)^k / (2k)!, S = t sum (-z)^k / (2k+1)!, d/dq (-q t^2)^k = -k t^2 (-z)^(k-1).
    double c = 0.0, s = 0.0, cq = 0.0, sq = 0.0;
    double term = 1.0, prev = 0.0;
    for (int k = 0; k < kSeriesTerms; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      c += term * kInvFactEven[ku];
      s += term * kInvFactOdd[ku];
      if (k > 0) {
        cq -= k * t * t * prev * kInvFactEven[ku];
        sq -= k * t * t * prev * kInvFactOdd[ku];
      }
      prev = term;
      term *= -z;
    }
    const double e = std::exp(-alpha * t);
    ec = e * c;
    es = e * t * s;
    ec_q = e * cq;
    es_q = e * t * sq;
  } else {
    if (q > 0.0) {
      const double wd = std::sqrt(q);
      const double e = std::exp(-alpha * t);
      ec = e * std::cos(wd * t);
      es = e * std::sin(wd * t) / wd;
    } else {
      // cosh/sinh built from exp(-(alpha -+ g) t) so that nothing overflows (alpha >= g).
      const double g = std::sqrt(-q);
      const double ep = std::exp(-(alpha - g) * t);
      const double em = std::exp(-(alpha + g) * t);
      ec = 0.5 * (ep + em);
      es = 0.5 * (ep - em) / g;
    }
    ec_q = -0.5 * t * es;
    es_q = (t * ec - es) / (2.0 * q);
  }
  FreeBasis b;
  b.ec = ec;
  b.es = es;
  b.dec_dwn = -t * zeta * ec + q_wn * ec_q;
  b.dec_dzeta = -t * wn * ec + q_zeta * ec_q;
  b.des_dwn = -t * zeta * es + q_wn * es_q;
  b.des_dzeta = -t * wn * es + q_zeta * es_q;
  return b;
}

double free_response(double t, double fn, double zeta, double d0, double v0) noexcept {
  const double wn = kTwoPi * fn;
  const FreeBasis b = free_basis(t, wn, zeta);
  return d0 * b.ec + (v0 + zeta * wn * d0) * b.es;
}

std::complex<double> frf_shape(FrfModel model, double w, double zeta) noexcept {
  using C = std::complex<double>;
  const C d(1.0 - w * w, 2.0 * zeta * w);
  const C tr = C(1.0, 2.0 * zeta * w) / d;
  switch (model) {
    case FrfModel::kReceptance:
    case FrfModel::kAccelerometer: return 1.0 / d;
    case FrfModel::kMobility: return C(0.0, w) / d;
    case FrfModel::kAccelerance: return -w * w / d;
    case FrfModel::kBaseRelative:
    case FrfModel::kEccentricMass:
    case FrfModel::kSeismometer: return w * w / d;
    case FrfModel::kTransmissibility: return tr;
    case FrfModel::kTransmittedForce: return w * w * tr;
  }
  return 1.0 / d;
}

int numerator_power(FrfModel model) noexcept {
  switch (model) {
    case FrfModel::kReceptance:
    case FrfModel::kAccelerometer:
    case FrfModel::kTransmissibility:
      return 0;
    case FrfModel::kMobility:
      return 1;
    case FrfModel::kAccelerance:
    case FrfModel::kBaseRelative:
    case FrfModel::kEccentricMass:
    case FrfModel::kSeismometer:
    case FrfModel::kTransmittedForce:
      return 2;
  }
  return 0;
}

namespace {
struct ModelName {
  FrfModel model;
  std::string_view name;
};
constexpr std::array<ModelName, 9> kModelNames{{
    {FrfModel::kReceptance, "receptance"},
    {FrfModel::kMobility, "mobility"},
    {FrfModel::kAccelerance, "accelerance"},
    {FrfModel::kBaseRelative, "base-relative"},
    {FrfModel::kTransmissibility, "transmissibility"},
    {FrfModel::kEccentricMass, "eccentric-mass"},
    {FrfModel::kTransmittedForce, "transmitted-force"},
    {FrfModel::kSeismometer, "seismometer"},
    {FrfModel::kAccelerometer, "accelerometer"},
}};
}  // namespace

std::optional<FrfModel> parse_frf_model(std::string_view name) noexcept {
  std::string n(name);
  for (char& c : n) {
    if (c == '_') c = '-';
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  for (const auto& m : kModelNames) {
    if (m.name == n) return m.model;
  }
  return std::nullopt;
}

std::string_view to_string(FrfModel model) noexcept {
  for (const auto& m : kModelNames) {
    if (m.model == model) return m.name;
  }
  return "receptance";
}

std::string_view to_string(ModelSource source) noexcept {
  switch (source) {
    case ModelSource::kOption:
      return "option";
    case ModelSource::kNames:
      return "names";
    case ModelSource::kHeader:
      return "header";
    case ModelSource::kCriterion:
      return "criterion";
    case ModelSource::kDefault:
      break;
  }
  return "default";
}

}  // namespace sdofid
