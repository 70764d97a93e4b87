// identify_frf: an FRF table -> f_n, zeta (THEORY.md sections 4-5).
//
// 1. The band: options.band, or the dominant peak (largest prominence) +- 4 half-power
//    bandwidths (at least +- 15 lines), cut at the minimum between it and any other
//    significant peak.
// 2. Peak picking and the half-power bandwidth (eq. 105 and its exact inversion per shape).
// 3. The Ceres fit of G shape(f / f_n; zeta) (+ residual terms when they pay for themselves by
//    BIC; of conj(H) when that fits better), weighted by the coherence when there is one; G is
//    then refitted as real when its phase is within 2.5 standard errors of 0 or 180 deg.
// 4. Refusals (kNotIdentifiable): a flat FRF, no local maximum, a peak less than 10 % above
//    its bases or less than 8 noise std (from second differences) above them, < 7 lines.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "fit/fit_quality.hpp"
#include "dsp/median.hpp"
#include "pipeline/check_options.hpp"
#include "sdofid/fit/frf_fit.hpp"
#include "sdofid/estimators/half_power.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid {
namespace {

using Complex = std::complex<double>;

// v averaged over 5 lines (fewer at the ends of [first, last)), at the lines of [first, last).
std::vector<double> five_line_average(const std::vector<double>& v, std::size_t first,
                                      std::size_t last) {
  std::vector<double> avg(v.size(), 0.0);
  for (std::size_t j = first; j < last; ++j) {
    const std::size_t a = std::max(first, j >= 2 ? j - 2 : 0), b = std::min(last, j + 3);
    double sum = 0.0;
    for (std::size_t i = a; i < b; ++i) sum += v[i];
    avg[j] = sum / static_cast<double>(b - a);
  }
  return avg;
}

// The first lines l <= k <= r (within [first, last)) where v falls to v[k] / sqrt(2) or below:
// the line-level half-power band around k.
std::pair<std::size_t, std::size_t> half_power_lines(const std::vector<double>& v, std::size_t k,
                                                     std::size_t first, std::size_t last) {
  const double level = v[k] / std::sqrt(2.0);
  std::size_t l = k, r = k;
  while (l > first && v[l] > level) --l;
  while (r + 1 < last && v[r] > level) ++r;
  return {l, r};
}

constexpr std::size_t kMinLines = 7;          // fewer lines in the band: refused
constexpr double kBandHalfWidths = 4.0;       // automatic band: peak +- 4 bandwidths ...
constexpr std::size_t kMinHalfLines = 15;     // ... and at least +- 15 lines
constexpr double kMinPeakToBase = 1.1;        // a resonance rises 10 % above its bases ...
constexpr double kMinProminenceSigmas = 3.0;  // ... and 3 noise std above the higher base;
constexpr double kMinResonanceF = 20.0;       // then the fit must explain it (F ratio)
constexpr double kSpikeFalseAlarm = 0.01;     // an unresolved peak: P(noise spike this high)
constexpr std::size_t kMaxWholeTableLines = 2048;  // last look at the whole table: up to this
constexpr double kPhaseWarningDeg = 45.0;     // |arg G| beyond this: model phase disagrees
constexpr double kLowCoherence = 0.6;

std::string num(double v, int digits = 6) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// A local maximum of |H| and its topographic prominence over [first, last).
struct ProminentPeak {
  std::size_t line = 0;
  double prominence = 0.0;
  double base = 0.0;                        // the higher of the two bases
  std::size_t left_min = 0, right_min = 0;  // lowest lines between it and a higher line
};

std::vector<ProminentPeak> prominent_peaks(const std::vector<double>& mag, std::size_t first,
                                           std::size_t last) {
  std::vector<ProminentPeak> out;
  for (std::size_t i = first + 1; i + 1 < last; ++i) {
    if (!(mag[i] > mag[i - 1])) continue;
    std::size_t plateau_end = i;  // a flat top counts once, at its first line
    while (plateau_end + 1 < last && mag[plateau_end + 1] == mag[i]) ++plateau_end;
    if (plateau_end + 1 >= last || !(mag[plateau_end + 1] < mag[i])) continue;
    ProminentPeak p;
    p.line = i;
    std::size_t lmin = i;
    for (std::size_t j = i; j-- > first;) {
      if (mag[j] > mag[i]) break;
      if (mag[j] < mag[lmin]) lmin = j;
    }
    std::size_t rmin = plateau_end;
    for (std::size_t j = plateau_end + 1; j < last; ++j) {
      if (mag[j] > mag[i]) break;
      if (mag[j] < mag[rmin]) rmin = j;
    }
    p.left_min = lmin;
    p.right_min = rmin;
    p.base = std::max(mag[lmin], mag[rmin]);
    p.prominence = mag[i] - p.base;
    out.push_back(p);
    i = plateau_end;
  }
  return out;
}

// Robust noise std per real component from second differences of H (a smooth FRF has nearly
// none away from the peak): e_j = H_j - (H_{j-1} + H_{j+1}) / 2 has variance 1.5 sigma^2 per
// component, and the median of |e| (Rayleigh) is 1.1774 sqrt(1.5) sigma; for magnitudes (real,
// Gaussian) it is 0.6745 sqrt(1.5) sigma.
double noise_std(const FrfRecord& frf, const std::vector<double>& mag, std::size_t first,
                 std::size_t last) {
  std::vector<double> e;
  for (std::size_t j = first + 1; j + 1 < last; ++j) {
    if (frf.has_phase) {
      e.push_back(std::abs(frf.response[j] - 0.5 * (frf.response[j - 1] + frf.response[j + 1])));
    } else {
      e.push_back(std::abs(mag[j] - 0.5 * (mag[j - 1] + mag[j + 1])));
    }
  }
  const double m = detail::median(e);
  return frf.has_phase ? m / (1.1774 * std::sqrt(1.5)) : m / (0.6745 * std::sqrt(1.5));
}

// The phase of the numerator of `model` at Omega = 1 (THEORY.md section 4), in degrees.
double numerator_phase_deg(FrfModel model) {
  switch (model) {
    case FrfModel::kMobility:
      return 90.0;
    case FrfModel::kAccelerance:
      return 180.0;
    default:
      return 0.0;
  }
}

double wrap_deg(double d) {
  d = std::fmod(d + 180.0, 360.0);
  if (d < 0.0) d += 360.0;
  return d - 180.0;
}

Estimate make_estimate(std::string method, double fn, double zeta) {
  Estimate e;
  e.method = std::move(method);
  e.natural_frequency_hz = fn;
  e.damping_ratio = zeta;
  if (std::isfinite(fn) && std::isfinite(zeta) && zeta < 1.0)
    e.damped_frequency_hz = damped_frequency_hz(fn, zeta);
  return e;
}

// The fitted half-power band 2 zeta f_n in line spacings at f_n.
double fitted_half_power_lines(const FrfFitResult& r, std::span<const double> f_band) {
  const auto it = std::lower_bound(f_band.begin(), f_band.end(), r.natural_frequency_hz);
  const std::size_t j =
      std::clamp<std::size_t>(static_cast<std::size_t>(it - f_band.begin()), 1, f_band.size() - 1);
  return 2.0 * r.damping_ratio * r.natural_frequency_hz / (f_band[j] - f_band[j - 1]);
}

double bic(const FrfFitResult& r) {
  const double m = static_cast<double>(r.residuals);
  return m * std::log(std::max(r.weighted_cost, 1e-300) / m) +
         static_cast<double>(r.parameters) * std::log(m);
}

// How the band is chosen without options.band: around the peak (and bandwidth) of |H|, or of
// its 5-line average; or the whole table.
enum class AutoBand { kHighestLine, kFiveLineAverage, kWholeTable };

// identify_frf with the automatic band chosen by `how`. `band_suspect` says whether the band
// failed: an error for |H| largest at its edge, or for a fit that explains too little of it;
// or an identification whose fitted f_n lies outside it.
Expected<Identification> identify_frf_in(const FrfRecord& frf, const IdentifyOptions& options,
                                         AutoBand how, bool& band_suspect) {
  band_suspect = false;
  const std::string& src = frf.source;
  const std::size_t n = frf.size();
  if (n == 0) return make_error(ErrorCode::kMalformedInput, "the FRF has no lines", src);
  if (frf.response.size() != n || (!frf.coherence.empty() && frf.coherence.size() != n))
    return make_error(ErrorCode::kInvalidArgument,
                      "the FRF's frequency, response and coherence differ in length", src);
  for (std::size_t j = 0; j < n; ++j) {
    if (!std::isfinite(frf.frequency_hz[j]) || frf.frequency_hz[j] < 0.0 ||
        (j > 0 && !(frf.frequency_hz[j] > frf.frequency_hz[j - 1])))
      return make_error(ErrorCode::kMalformedInput,
                        "the FRF's frequencies must be >= 0 and strictly increasing (line " +
                            std::to_string(j + 1) + ")",
                        src);
    if (!std::isfinite(frf.response[j].real()) || !std::isfinite(frf.response[j].imag()))
      return make_error(
          ErrorCode::kMalformedInput,
          "the FRF has a value that is not finite (line " + std::to_string(j + 1) + ")", src);
  }
  if (options.band && !(options.band->low_hz < options.band->high_hz))
    return make_error(ErrorCode::kInvalidArgument,
                      "the band must have low < high (" + num(options.band->low_hz) + ":" +
                          num(options.band->high_hz) + ")",
                      src);
  if (options.mass_kg && !(*options.mass_kg > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "the mass must be positive", src);

  const FrfModel model = options.model;
  const std::string model_name(to_string(model));
  std::vector<double> mag(n);
  for (std::size_t j = 0; j < n; ++j)
    mag[j] = frf.has_phase ? std::abs(frf.response[j]) : std::abs(frf.response[j].real());

  Identification id;
  id.kind = "frf";
  id.source = src;
  id.channel = frf.name;
  id.model = model_name;
  id.samples = n;
  id.mass_kg = options.mass_kg;

  // DC lines carry nothing about a resonance (and are often spurious): never used.
  std::size_t positive = 0;
  while (positive < n && !(frf.frequency_hz[positive] > 0.0)) ++positive;

  // ---- 1. The band.
  std::size_t first = positive, last = n;
  if (options.band) {
    while (first < n && frf.frequency_hz[first] < options.band->low_hz) ++first;
    last = first;
    while (last < n && frf.frequency_hz[last] <= options.band->high_hz) ++last;
    if (last - first < kMinLines)
      return make_error(ErrorCode::kNotIdentifiable,
                        "the band " + num(options.band->low_hz) + "-" + num(options.band->high_hz) +
                            " Hz holds " + std::to_string(last - first) + " FRF lines; at least " +
                            std::to_string(kMinLines) + " are needed",
                        src);
  } else if (n - positive < kMinLines) {
    return make_error(ErrorCode::kNotIdentifiable,
                      "the FRF has " + std::to_string(n - positive) + " lines; at least " +
                          std::to_string(kMinLines) + " are needed",
                      src);
  }
  {
    const auto [lo, hi] = std::minmax_element(mag.begin() + static_cast<std::ptrdiff_t>(first),
                                              mag.begin() + static_cast<std::ptrdiff_t>(last));
    if (!(*hi > *lo))
      return make_error(ErrorCode::kNotIdentifiable,
                        "the FRF is flat (|H| = " + num(*hi) + " on every line" +
                            (options.band ? " of the band" : "") + "): no resonance",
                        src);
  }
  const double sigma = noise_std(frf, mag, first, last);
  // The automatic band's peak and its bandwidth are read from |H| or from its 5-line average.
  const bool averaged = how == AutoBand::kFiveLineAverage;
  const std::vector<double> avg_mag =
      averaged ? five_line_average(mag, first, last) : std::vector<double>{};
  const std::vector<double>& peak_mag = averaged ? avg_mag : mag;
  const std::vector<ProminentPeak> peaks = prominent_peaks(peak_mag, first, last);
  auto dominant = std::max_element(
      peaks.begin(), peaks.end(),
      [](const ProminentPeak& a, const ProminentPeak& b) { return a.prominence < b.prominence; });
  if (dominant == peaks.end()) {
    const std::size_t top =
        static_cast<std::size_t>(std::max_element(mag.begin() + static_cast<std::ptrdiff_t>(first),
                                                  mag.begin() + static_cast<std::ptrdiff_t>(last)) -
                                 mag.begin());
    return make_error(ErrorCode::kNotIdentifiable,
                      "no peak " + std::string(options.band ? "in the band" : "in the FRF") +
                          ": |H| is largest at its edge (" + num(frf.frequency_hz[top]) +
                          " Hz), with no local maximum inside",
                      src);
  }
  const ProminentPeak main_peak = *dominant;
  if (peak_mag[main_peak.line] < kMinPeakToBase * main_peak.base ||
      main_peak.prominence < kMinProminenceSigmas * sigma)
    return make_error(
        ErrorCode::kNotIdentifiable,
        "no resonance" + std::string(options.band ? " in the band" : "") + ": the highest peak (" +
            num(frf.frequency_hz[main_peak.line]) + " Hz) rises only " +
            num(100.0 * (peak_mag[main_peak.line] / std::max(main_peak.base, 1e-300) - 1.0), 3) +
            " % above its surroundings (" + num(main_peak.prominence / std::max(sigma, 1e-300), 3) +
            " noise std)",
        src);

  if (!options.band && how == AutoBand::kWholeTable) {
    id.band = Band{frf.frequency_hz[first], frf.frequency_hz[last - 1]};
  } else if (!options.band) {
    // Peak +- 4 line-level half-power bandwidths, at least +- 15 lines, cut at other peaks. The
    // bandwidth is that of |H| or of its 5-line average, whichever is wider: at low SNR a noise
    // spike on the top of a broad peak would make the raw one a line or two, the band too narrow
    // to show the resonance (and its F test fail).
    const std::size_t k = main_peak.line;
    auto [l, r] = half_power_lines(peak_mag, k, first, last);
    const auto [sl, sr] = half_power_lines(five_line_average(mag, first, last), k, first, last);
    if (sr - sl > r - l) l = sl, r = sr;
    const double spacing =
        (frf.frequency_hz[std::min(k + 1, last - 1)] - frf.frequency_hz[k > first ? k - 1 : k]) /
        static_cast<double>(std::min(k + 1, last - 1) - (k > first ? k - 1 : k));
    const double bw = std::max(frf.frequency_hz[r] - frf.frequency_hz[l], 2.0 * spacing);
    const double fk = frf.frequency_hz[k];
    double lo_f = fk - kBandHalfWidths * bw, hi_f = fk + kBandHalfWidths * bw;
    std::size_t b_first = first, b_last = last;
    while (b_first < k && frf.frequency_hz[b_first] < lo_f) ++b_first;
    while (b_last > k + 1 && frf.frequency_hz[b_last - 1] > hi_f) --b_last;
    b_first = std::min(b_first, k >= first + kMinHalfLines ? k - kMinHalfLines : first);
    b_last = std::max(b_last, std::min(last, k + kMinHalfLines + 1));
    // Other significant peaks: cut at the lowest line between them and the main peak.
    const double significant = std::max(0.1 * main_peak.prominence, 6.0 * sigma);
    for (const ProminentPeak& p : peaks) {
      if (p.line == k || p.prominence < significant) continue;
      if (p.line < k && p.line >= b_first) {
        std::size_t m = p.line;
        for (std::size_t j = p.line; j < k; ++j)
          if (peak_mag[j] < peak_mag[m]) m = j;
        b_first = std::max(b_first, m);
      } else if (p.line > k && p.line < b_last) {
        std::size_t m = p.line;
        for (std::size_t j = k + 1; j <= p.line; ++j)
          if (peak_mag[j] < peak_mag[m]) m = j;
        b_last = std::min(b_last, m + 1);
      }
    }
    first = b_first;
    last = b_last;
    id.band = Band{frf.frequency_hz[first], frf.frequency_hz[last - 1]};
  } else {
    id.band = *options.band;
  }
  const std::size_t used = last - first;
  id.samples_used = used;
  if (used < kMinLines)
    return make_error(ErrorCode::kNotIdentifiable,
                      "the resonance's band holds only " + std::to_string(used) + " lines", src);

  const std::span<const double> f_all(frf.frequency_hz);
  const std::span<const double> f_band = f_all.subspan(first, used);
  const std::span<const Complex> h_band =
      std::span<const Complex>(frf.response).subspan(first, used);

  // ---- 2. Peak picking and half-power bandwidth.
  HalfPowerOptions hpo;
  hpo.model = model;
  // The 5-line average of |H| over the band and its highest line: at low SNR they show a broad
  // peak where a noise spike can top |H| (a second look at the peak, and a second fit start).
  const std::vector<double> band_avg = five_line_average(mag, first, last);
  const auto avg_top = static_cast<std::size_t>(
      std::max_element(band_avg.begin() + static_cast<std::ptrdiff_t>(first),
                       band_avg.begin() + static_cast<std::ptrdiff_t>(last)) -
      band_avg.begin());
  PeakPick peak = pick_peak(f_all, mag, model, first, last);
  if (!peak.interior && how != AutoBand::kHighestLine) {
    // A second look (see identify_frf): the highest line is noise at the band's edge; the peak
    // is the highest line of |H| within the half-power band of its 5-line average.
    const auto [l, r] = half_power_lines(band_avg, avg_top, first, last);
    if (r >= l + 2) peak = pick_peak(f_all, mag, model, l, r + 1);
  }
  if (!peak.interior) {
    band_suspect = true;
    return make_error(ErrorCode::kNotIdentifiable,
                      "no peak in the band: |H| is largest at its edge (" +
                          num(frf.frequency_hz[peak.line]) + " Hz)",
                      src);
  }
  Estimate pick = make_estimate("peak_pick", peak.frequency_hz, kNaN);
  pick.note = "interpolated peak of |H|; peak picking gives no damping";
  pick.numbers = {{"peak_magnitude", peak.magnitude},
                  {"peak_line_hz", frf.frequency_hz[peak.line]}};
  id.estimates.push_back(pick);

  const auto hp = half_power(f_all, mag, hpo, first, last);
  double start_fn = peak.frequency_hz, start_zeta = kNaN;
  if (hp) {
    Estimate approx = make_estimate("half_power", hp->peak.frequency_hz, hp->damping_ratio_approx);
    approx.numbers = {{"lower_hz", hp->lower_hz},
                      {"upper_hz", hp->upper_hz},
                      {"peak_magnitude", hp->peak.magnitude},
                      {"lines_in_band", static_cast<double>(hp->lines_in_band)},
                      {"band_lines", hp->band_lines}};
    approx.note = "eq. 105: zeta = (f2 - f1) / (2 f_peak)";
    Estimate exact =
        make_estimate("half_power_exact", hp->natural_frequency_hz_exact, hp->damping_ratio_exact);
    exact.numbers = approx.numbers;
    exact.note = "exact half-power relation of the " + model_name + " shape (THEORY.md section 5)";
    if (!std::isfinite(hp->damping_ratio_exact)) {
      exact.valid = false;
      exact.note = "the half-power band admits no exact " + model_name + " inversion";
    }
    if (!hp->resolved) {
      id.warnings.push_back("half-power band holds only " + num(hp->band_lines, 2) +
                            " lines: the half-power estimate is unresolved");
      approx.valid = false;
      exact.valid = false;
      approx.note += "; unresolved (" + num(hp->band_lines, 2) + " lines in the band)";
      exact.note += "; unresolved (" + num(hp->band_lines, 2) + " lines in the band)";
    }
    id.estimates.push_back(approx);
    id.estimates.push_back(exact);
    if (std::isfinite(hp->damping_ratio_exact)) {
      start_fn = hp->natural_frequency_hz_exact;
      start_zeta = hp->damping_ratio_exact;
    } else {
      start_zeta = hp->damping_ratio_approx;
    }
  } else {
    Estimate approx = make_estimate("half_power", kNaN, kNaN);
    approx.valid = false;
    approx.note = hp.error().message;
    id.estimates.push_back(approx);
    id.warnings.push_back("half-power estimate unavailable: " + hp.error().message);
  }
  if (!(start_zeta > 0.0)) {
    // A line-level bandwidth, at least one line wide.
    const auto [l, r] = half_power_lines(mag, peak.line, first, last);
    start_zeta = std::max(frf.frequency_hz[r] - frf.frequency_hz[l], 1e-9) / (2.0 * start_fn);
  }
  start_zeta = std::clamp(start_zeta, 1e-6, 1.0);

  // ---- 3. The fit.
  std::vector<double> sig;
  if (!frf.coherence.empty()) {
    sig = coherence_noise_std(h_band, std::span<const double>(frf.coherence).subspan(first, used));
  }
  FrfFitOptions fo;
  fo.model = model;
  fo.initial_natural_frequency_hz = start_fn;
  fo.initial_damping_ratio = start_zeta;
  fo.magnitude_only = !frf.has_phase;
  fo.max_iterations = options.max_iterations;
  auto fit = fit_frf(f_band, h_band, sig, fo);
  {
    // The half-power start reads |H| line by line: at low SNR a noise spike on a broad peak
    // makes it a narrow one, beyond the reach of the fit's start search. Where the 5-line
    // average of |H| says otherwise (a width 2x off), the fit from there too; the better stays.
    const auto [l, r] = half_power_lines(band_avg, avg_top, first, last);
    const double fs_hz = frf.frequency_hz[avg_top];
    const double zs =
        std::clamp((frf.frequency_hz[r] - frf.frequency_hz[l]) / (2.0 * fs_hz), 1e-6, 1.0);
    if (zs > 2.0 * start_zeta || zs < 0.5 * start_zeta) {
      FrfFitOptions so = fo;
      so.initial_natural_frequency_hz = fs_hz;
      so.initial_damping_ratio = zs;
      auto other = fit_frf(f_band, h_band, sig, so);
      if (other && (!fit || other->weighted_cost < fit->weighted_cost)) fit = std::move(other);
    }
  }
  if (fit && frf.has_phase) {
    FrfFitOptions co = fo;
    co.conjugate = true;
    auto conj = fit_frf(f_band, h_band, sig, co);
    if (conj && conj->weighted_cost < fit->weighted_cost) {
      fit = std::move(conj);
      fo = co;
      id.warnings.push_back(
          "the phase rises through the resonance: the FRF is written in the opposite sign "
          "convention (H(-w)); its conjugate was fitted");
    }
  }
  bool residual_terms = false;
  if (fit && frf.has_phase && used >= 12) {
    FrfFitOptions ro = fo;
    ro.upper_residual = ro.lower_residual = true;
    ro.initial_natural_frequency_hz = fit->natural_frequency_hz;
    ro.initial_damping_ratio = fit->damping_ratio;
    ro.initial_search = false;  // started at the plain fit's solution
    auto res = fit_frf(f_band, h_band, sig, ro);
    if (res && bic(*res) < bic(*fit)) {
      fit = std::move(res);
      residual_terms = true;
    }
  }

  // A gain whose phase is consistent with 0 or 180 deg (within 2.5 standard errors) is fitted
  // as real, the physical gain of the right model: std(f_n) then drops (no phase to trade).
  double free_phase_deg = kNaN, free_phase_std_deg = kNaN;
  bool real_gain = false;
  if (fit && frf.has_phase) {
    const double ph = std::arg(fit->gain);
    free_phase_deg = ph * 180.0 / std::numbers::pi;
    free_phase_std_deg = fit->gain_phase_std_rad * 180.0 / std::numbers::pi;
    const double off = std::min(std::abs(ph), std::numbers::pi - std::abs(ph));
    if (std::isfinite(fit->gain_phase_std_rad) && off <= 2.5 * fit->gain_phase_std_rad) {
      FrfFitOptions go = fo;
      go.upper_residual = go.lower_residual = residual_terms;
      go.real_gain = true;
      go.initial_natural_frequency_hz = fit->natural_frequency_hz;
      go.initial_damping_ratio = fit->damping_ratio;
      go.initial_search = false;
      auto real = fit_frf(f_band, h_band, sig, go);
      if (real && real->converged) {
        fit = std::move(real);
        real_gain = true;
      }
    }
  }

  // Is there a resonance at all? A noisy FRF's highest line can look like a peak; the fitted
  // resonance must explain the band's variation about its mean (the null model, 2 parameters,
  // 1 for magnitudes) significantly: F = R^2 / (1 - R^2) (N - p) / (p - p0). This, not the
  // height of a single line, decides, so a low-SNR FRF with many lines is still identified.
  if (fit) {
    const double p0 = frf.has_phase ? 2.0 : 1.0;
    const double p = static_cast<double>(fit->parameters);
    const double dof = static_cast<double>(fit->residuals) - p;
    const double r2 = std::clamp(fit->r_squared, 0.0, 1.0 - 1e-300);
    const double f_ratio = p > p0 && dof > 0.0 ? r2 / (1.0 - r2) * dof / (p - p0) : 0.0;
    if (!(f_ratio > kMinResonanceF)) {
      band_suspect = true;
      return make_error(ErrorCode::kNotIdentifiable,
                        "no resonance" + std::string(options.band ? " in the band" : "") +
                            ": the best-fitting resonance explains only " + num(100.0 * r2, 3) +
                            " % of the FRF's variation there (F = " + num(f_ratio, 3) + ", needs " +
                            num(kMinResonanceF, 2) + "): noise without a resonance?",
                        src);
    }
    // An unresolved fit (a half-power band under one line) rests on its highest line or two,
    // and the F test does not know that f_n was free to settle on the highest of `used` noisy
    // lines. That line must rise above the band's median |H| by more than the largest of `used`
    // noise lines does but once in 1 / kSpikeFalseAlarm: with the Rayleigh tail P(|e| > t sigma)
    // = exp(-t^2 / 2), t = sqrt(2 ln(used / kSpikeFalseAlarm)).
    const double resolved_lines = fitted_half_power_lines(*fit, f_band);
    if (resolved_lines < 1.0) {
      const std::span<const double> band_mag(mag.data() + first, used);
      const double rise =
          (*std::max_element(band_mag.begin(), band_mag.end()) - detail::median(band_mag)) / sigma;
      const double needed = std::sqrt(2.0 * std::log(static_cast<double>(used) / kSpikeFalseAlarm));
      if (!(rise > needed)) {
        band_suspect = true;
        return make_error(
            ErrorCode::kNotIdentifiable,
            "no resonance" + std::string(options.band ? " in the band" : "") +
                ": the fitted peak is unresolved (its half-power band spans " +
                num(resolved_lines, 2) + " lines) and its highest line rises only " + num(rise, 3) +
                " noise std above the median |H|, which the largest of " + std::to_string(used) +
                " noise lines exceeds more often than once in " + num(1.0 / kSpikeFalseAlarm, 3) +
                " (needs " + num(needed, 3) +
                "): a noise spike? Finer lines or more averages would tell",
            src);
      }
    }
  }

  Estimate fe = make_estimate("frf_fit", kNaN, kNaN);
  if (fit) {
    const FrfFitResult& r = *fit;
    fe = make_estimate("frf_fit", r.natural_frequency_hz, r.damping_ratio);
    fe.natural_frequency_hz_std = r.natural_frequency_hz_std;
    fe.damping_ratio_std = r.damping_ratio_std;
    fe.numbers = {{"gain_re", r.gain.real()},
                  {"gain_im", r.gain.imag()},
                  {"gain_abs", std::abs(r.gain)},
                  {"gain_abs_std", r.gain_abs_std},
                  {"gain_phase_deg", std::arg(r.gain) * 180.0 / std::numbers::pi},
                  {"correlation_fn_zeta", r.correlation_fn_zeta},
                  {"r_squared", r.r_squared},
                  {"nrmse", r.nrmse},
                  {"conjugated", r.conjugate ? 1.0 : 0.0},
                  {"real_gain", real_gain ? 1.0 : 0.0},
                  {"free_gain_phase_deg", free_phase_deg},
                  {"free_gain_phase_std_deg", free_phase_std_deg},
                  {"residual_terms", residual_terms ? 1.0 : 0.0}};
    if (residual_terms) {
      fe.numbers.push_back({"upper_residual_re", r.upper_residual.real()});
      fe.numbers.push_back({"upper_residual_im", r.upper_residual.imag()});
      fe.numbers.push_back({"lower_residual_re", r.lower_residual.real()});
      fe.numbers.push_back({"lower_residual_im", r.lower_residual.imag()});
    }
    fe.note = std::string(r.magnitude_only ? "|G| |shape| fitted to |H| (no phase)"
                                           : "complex G shape fitted to H") +
              (real_gain ? " (G real: its fitted phase is consistent with 0 or 180 deg)" : "") +
              (sig.empty() ? "" : ", weighted by coherence") +
              (residual_terms ? ", with upper and lower residual terms" : "");
    id.fit = detail::fit_quality(r);
    if (!r.converged) id.warnings.push_back("the FRF fit did not converge: " + r.termination);
    const double band_lo = f_band.front(), band_hi = f_band.back();
    if (!(r.natural_frequency_hz >= band_lo && r.natural_frequency_hz <= band_hi)) {
      band_suspect = true;
      fe.valid = false;
      fe.note += "; f_n outside the band";
      id.warnings.push_back("the fitted f_n (" + num(r.natural_frequency_hz) +
                            " Hz) lies outside the band " + num(band_lo) + "-" + num(band_hi) +
                            " Hz");
    }
    if (r.damping_ratio <= 1.01e-8) {
      fe.valid = false;
      fe.note += "; zeta at its lower bound";
      id.warnings.push_back("the fitted zeta ran to its lower bound: the damping is not resolved");
    } else {
      // The fitted half-power band in lines: below one line zeta rests on the tails of an
      // unresolved peak (its phase mostly), which the gain and residual terms also shape.
      const double fitted_lines = fitted_half_power_lines(r, f_band);
      fe.numbers.push_back({"fitted_half_power_lines", fitted_lines});
      if (fitted_lines < 1.0)
        id.warnings.push_back("the fitted half-power band spans only " + num(fitted_lines, 2) +
                              " lines: zeta is resolution-limited (it rests on the tails of an "
                              "unresolved peak); finer lines are needed to trust it");
    }
    if (frf.has_phase && fe.valid && r.r_squared > 0.5) {
      const double phase =
          wrap_deg(std::isfinite(free_phase_deg) ? free_phase_deg
                                                 : std::arg(r.gain) * 180.0 / std::numbers::pi);
      if (std::abs(phase) > kPhaseWarningDeg) {
        std::string like;
        for (FrfModel m : {FrfModel::kReceptance, FrfModel::kMobility, FrfModel::kAccelerance}) {
          const double d = wrap_deg(numerator_phase_deg(m) - numerator_phase_deg(model) - phase);
          if (std::abs(d) < kPhaseWarningDeg && m != model)
            like = " (it looks like " + std::string(to_string(m)) + " data)";
        }
        id.warnings.push_back(
            "the fitted phase suggests this is not " +
            std::string(std::string_view("aeiou").find(model_name[0]) != std::string_view::npos
                            ? "an "
                            : "a ") +
            model_name + " FRF: near resonance the data's phase is " + num(phase, 3) +
            " deg from the model's, which the fitted complex gain absorbs" + like +
            "; e.g. acceleration data fitted as receptance, or an inverted sign convention");
      }
    }
    if (!frf.coherence.empty()) {
      // Mean coherence over the fitted half-power band (at least the 3 nearest lines).
      const double fn = r.natural_frequency_hz, half = r.damping_ratio * fn;
      double s = 0.0;
      std::size_t c = 0;
      for (std::size_t j = first; j < last; ++j) {
        if (std::abs(frf.frequency_hz[j] - fn) <= half) {
          s += frf.coherence[j];
          ++c;
        }
      }
      if (c < 3) {
        std::vector<std::pair<double, std::size_t>> near;
        for (std::size_t j = first; j < last; ++j)
          near.emplace_back(std::abs(frf.frequency_hz[j] - fn), j);
        std::sort(near.begin(), near.end());
        s = 0.0;
        c = 0;
        for (std::size_t q = 0; q < std::min<std::size_t>(3, near.size()); ++q, ++c)
          s += frf.coherence[near[q].second];
      }
      const double mean = c ? s / static_cast<double>(c) : kNaN;
      fe.numbers.push_back({"coherence_near_resonance", mean});
      if (mean < kLowCoherence)
        id.warnings.push_back("coherence near the resonance is low (" + num(mean, 2) +
                              "): noise, leakage or nonlinearity; the estimates are less reliable");
    }
  } else {
    fe.valid = false;
    fe.note = fit.error().message;
    id.warnings.push_back("the FRF fit failed: " + fit.error().message);
  }
  id.estimates.push_back(fe);

  // ---- The recommendation: the fit, else the best half-power estimate.
  const Estimate* rec = nullptr;
  for (const char* method : {"frf_fit", "half_power_exact", "half_power"}) {
    for (const Estimate& e : id.estimates) {
      if (e.method == method && e.valid && std::isfinite(e.natural_frequency_hz) &&
          std::isfinite(e.damping_ratio)) {
        rec = &e;
        break;
      }
    }
    if (rec) break;
  }
  if (!rec) {
    // Nothing fully valid: the fit, when it produced numbers, with the warnings above.
    for (const Estimate& e : id.estimates)
      if (e.method == "frf_fit" && std::isfinite(e.natural_frequency_hz) &&
          std::isfinite(e.damping_ratio))
        rec = &e;
  }
  if (!rec)
    return make_error(ErrorCode::kNotIdentifiable,
                      "no estimator identified the resonance near " + num(peak.frequency_hz) +
                          " Hz" + (fit ? "" : ": " + fit.error().message),
                      src);
  if (rec->method != "frf_fit")
    id.warnings.push_back("recommending the " + rec->method +
                          " estimate: the FRF fit is not usable");
  id.recommended = *rec;

  if (options.mass_kg && std::isfinite(id.recommended.natural_frequency_hz))
    id.physical = physical_parameters(*options.mass_kg, id.recommended.natural_frequency_hz,
                                      id.recommended.damping_ratio);

  if (options.keep_curves) {
    id.curves.x.assign(f_band.begin(), f_band.end());
    std::vector<Complex> model_values;
    if (fit) model_values = evaluate_frf_fit(*fit, f_band);
    for (std::size_t j = 0; j < used; ++j) {
      if (frf.has_phase) {
        id.curves.data.push_back(h_band[j].real());
        id.curves.data_imag.push_back(h_band[j].imag());
      } else {
        id.curves.data.push_back(mag[first + j]);
      }
      if (fit) {
        id.curves.fit.push_back(model_values[j].real());
        if (frf.has_phase) id.curves.fit_imag.push_back(model_values[j].imag());
      }
    }
  }

  id.report = "FRF '" + frf.name + "' (" + model_name + "), " + std::to_string(used) +
              " lines in " + num(id.band->low_hz) + "-" + num(id.band->high_hz) +
              " Hz: f_n = " + num(id.recommended.natural_frequency_hz, 7) + " Hz";
  if (std::isfinite(id.recommended.natural_frequency_hz_std))
    id.report += " +- " + num(id.recommended.natural_frequency_hz_std, 2);
  id.report += ", zeta = " + num(id.recommended.damping_ratio, 5);
  if (std::isfinite(id.recommended.damping_ratio_std))
    id.report += " +- " + num(id.recommended.damping_ratio_std, 2);
  id.report += " (" + id.recommended.method + ")";
  if (hp)
    id.report += "; half-power: f_peak = " + num(hp->peak.frequency_hz, 7) +
                 " Hz, zeta = " + num(hp->damping_ratio_approx, 4) + " (eq. 105), " +
                 num(hp->damping_ratio_exact, 4) + " (exact)";
  if (fit) id.report += "; fit R^2 = " + num(fit->r_squared, 4);
  return id;
}

}  // namespace

Expected<Identification> identify_frf(const FrfRecord& frf, const IdentifyOptions& options) {
  if (auto ok = detail::check_options(options, frf); !ok) return std::unexpected(ok.error());
  bool band_suspect = false;
  auto id = identify_frf_in(frf, options, AutoBand::kHighestLine, band_suspect);
  if (options.band || !band_suspect) return id;
  // At low SNR a noise spike on the top of a broad peak, or on the floor beside it, can make
  // the automatic band too narrow, or put it elsewhere, to show the resonance. Before refusing
  // (or reporting an f_n outside the band), the band is chosen from the 5-line average of |H|,
  // then it is the whole table; the F test decides each time.
  for (const AutoBand how : {AutoBand::kFiveLineAverage, AutoBand::kWholeTable}) {
    // The whole table only for a short one, where a broad peak can span it (its fit's start
    // search costs about 0.1 s per 1000 lines, paid mostly for noise that is then refused).
    if (how == AutoBand::kWholeTable && frf.size() > kMaxWholeTableLines) break;
    auto again = identify_frf_in(frf, options, how, band_suspect);
    if (!again || band_suspect) continue;
    again->warnings.push_back(
        std::string("the band around the highest line of |H| (a noise spike?) did not hold the "
                    "resonance; ") +
        (how == AutoBand::kWholeTable ? "the whole table was fitted instead"
                                      : "it was chosen around the peak of |H|'s 5-line average"));
    return again;
  }
  return id;
}

}  // namespace sdofid
