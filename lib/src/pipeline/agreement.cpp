// Do several estimates of one pole agree (pipeline/agreement.hpp)?
#include "pipeline/agreement.hpp"

#include <cmath>

#include "output/format.hpp"
#include "pipeline/modes.hpp"

namespace sdofid::detail {

double chi2_quantile(double k, double z) noexcept {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

Pooled pool(const std::vector<double>& v, const std::vector<double>& s) {
  double sw = 0.0, swv = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double w = 1.0 / (s[i] * s[i]);
    sw += w;
    swv += w * v[i];
  }
  Pooled p;
  p.value = swv / sw;
  for (std::size_t i = 0; i < v.size(); ++i) p.chi2 += std::pow((v[i] - p.value) / s[i], 2.0);
  const double dof = static_cast<double>(v.size()) - 1.0;
  p.std = std::sqrt(1.0 / sw) * std::sqrt(std::max(1.0, dof > 0 ? p.chi2 / dof : 1.0));
  return p;
}

std::vector<std::string> disagreements(const std::vector<ChannelResult>& ch) {
  const auto num = [](double v, int digits) { return significant(v, digits); };
  std::vector<std::string> w;
  for (std::size_t i = 0; i < ch.size(); ++i) {
    for (std::size_t j = i + 1; j < ch.size(); ++j) {
      const ModeEstimate &a = ch[i].estimate, &b = ch[j].estimate;
      const bool f_off = sigmas_apart(a.natural_frequency_hz, a.natural_frequency_hz_std,
                                      b.natural_frequency_hz, b.natural_frequency_hz_std) > kDisagreeSigmas;
      const bool z_off = sigmas_apart(a.damping_ratio, a.damping_ratio_std, b.damping_ratio,
                                      b.damping_ratio_std) > kDisagreeSigmas;
      if (!f_off && !z_off) continue;
      w.push_back("the channels " + ch[i].channel + " and " + ch[j].channel + " disagree beyond " +
                  "their errors: f_n " + num(a.natural_frequency_hz, 6) + " and " +
                  num(b.natural_frequency_hz, 6) + " Hz, zeta " + num(a.damping_ratio, 4) +
                  " and " + num(b.damping_ratio, 4) +
                  " (different modes, a nonlinearity, or a sensor problem); the joint estimate "
                  "averages them");
    }
  }
  return w;
}

}  // namespace sdofid::detail
