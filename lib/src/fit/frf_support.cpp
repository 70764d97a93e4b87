// What the FRF fits share (fit/frf_support.hpp).
#include "fit/frf_support.hpp"

#include <cmath>

namespace sdofid::detail {

using Complex = std::complex<double>;

ShapeEval shape_with_derivatives(FrfModel model, double w, double z) noexcept {
  const Complex i(0.0, 1.0);
  const Complex d(1.0 - w * w, 2.0 * z * w);
  const Complex dd_dw(-2.0 * w, 2.0 * z);
  const Complex dd_dz(0.0, 2.0 * w);
  Complex n = 1.0, dn_dw = 0.0, dn_dz = 0.0;
  switch (model) {
    case FrfModel::kReceptance:
    case FrfModel::kAccelerometer:
      break;
    case FrfModel::kMobility:
      n = i * w;
      dn_dw = i;
      break;
    case FrfModel::kAccelerance:
      n = -w * w;
      dn_dw = -2.0 * w;
      break;
    case FrfModel::kBaseRelative:
    case FrfModel::kEccentricMass:
    case FrfModel::kSeismometer:
      n = w * w;
      dn_dw = 2.0 * w;
      break;
    case FrfModel::kTransmissibility:
      n = Complex(1.0, 2.0 * z * w);
      dn_dw = Complex(0.0, 2.0 * z);
      dn_dz = Complex(0.0, 2.0 * w);
      break;
    case FrfModel::kTransmittedForce:
      n = Complex(w * w, 2.0 * z * w * w * w);
      dn_dw = Complex(2.0 * w, 6.0 * z * w * w);
      dn_dz = Complex(0.0, 2.0 * w * w * w);
      break;
  }
  ShapeEval e;
  e.h = n / d;
  e.dh_dw = (dn_dw - e.h * dd_dw) / d;
  e.dh_dz = (dn_dz - e.h * dd_dz) / d;
  return e;
}

bool noise_grows_with_magnitude(std::span<const Complex> y, std::span<const double> r,
                                std::size_t gs) noexcept {
  const std::size_t n = y.size();
  if (gs == 0 || r.size() != n * gs || n < 3) return false;
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const double x = std::norm(y[j]);
    double u = 0;
    for (std::size_t k = 0; k < gs; ++k) u += r[gs * j + k] * r[gs * j + k];
    sx += x, sy += u, sxx += x * x, syy += u * u, sxy += x * u;
  }
  const double nn = static_cast<double>(n);
  const double cxx = sxx - sx * sx / nn, cyy = syy - sy * sy / nn, cxy = sxy - sx * sy / nn;
  if (!(cxx > 0.0) || !(cyy > 0.0) || !(cxy > 0.0)) return false;
  return nn * cxy * cxy / (cxx * cyy) > kHeteroscedasticChi2;
}

}  // namespace sdofid::detail
