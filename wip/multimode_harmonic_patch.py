p='lib/src/pipeline/identify_decay.cpp'
s=open(p).read()
old='''// A peak within 6 % of an integer multiple (above 1.5) of f_d is a harmonic: a nonlinearity.
constexpr double kHarmonicTolerance = 0.06;'''
new='''// A peak within 6 % of an integer multiple (above 1.5) of f_d is a harmonic: a nonlinearity,
// but only a weak one: a distortion harmonic of a decaying oscillation stands far below its
// fundamental (the nonlinear field records' 1-3 % of its spectral peak; a pendulum released at
// 60 deg: theta0^2 / 192, 0.6 %), so a near-integer peak above 10 % of the dominant one is
// another mode (multimode decays: 11 % at 2.98 and 7.4 f_d).
constexpr double kHarmonicTolerance = 0.06;
constexpr double kHarmonicMaxOverDominant = 0.10;

// Is a peak of `magnitude` at `ratio` x f_d a harmonic of a dominant peak of `dominant`?
bool is_harmonic(double ratio, double magnitude, double dominant) {
  return ratio > 1.5 && std::abs(ratio - std::round(ratio)) < kHarmonicTolerance * std::round(ratio) &&
         !(magnitude > kHarmonicMaxOverDominant * dominant);
}'''
assert old in s; s=s.replace(old,new)
old='''    const double ratio = p.frequency_hz / f_dom;
    if (ratio > 1.5 && std::abs(ratio - std::round(ratio)) < kHarmonicTolerance * std::round(ratio)) {'''
new='''    const double ratio = p.frequency_hz / f_dom;
    if (is_harmonic(ratio, p.magnitude, speaks.front().magnitude)) {'''
assert old in s; s=s.replace(old,new)
old='''  SpectralModes m;
  m.isolate_high_hz = fs / 2.0;
  const double f_dom = spec.dominant_hz;
  if (opt.band || !std::isfinite(f_dom)) return m;
  const std::vector<SpectralPeak>& speaks = spec.peaks;'''
new='''  SpectralModes m;
  m.isolate_high_hz = fs / 2.0;
  const double f_dom = spec.dominant_hz;
  if (opt.band || !std::isfinite(f_dom)) return m;
  const std::vector<SpectralPeak>& speaks = spec.peaks;
  if (!speaks.empty()) m.dominant_magnitude = speaks.front().magnitude;'''
assert old in s; s=s.replace(old,new)
old='''std::optional<double> residual_mode_hz(const DecayWindow& w, double fs, const DecayFitResult& fit,
                                       const DecayFitOptions& fo) {'''
new='''std::optional<double> residual_mode_hz(const DecayWindow& w, double fs, const DecayFitResult& fit,
                                       const DecayFitOptions& fo, double dominant_magnitude) {'''
assert old in s; s=s.replace(old,new)
old='''    const bool harm = ratio > 1.5 && std::abs(ratio - std::round(ratio)) < kHarmonicTolerance * std::round(ratio);'''
new='''    const bool harm = is_harmonic(ratio, p.magnitude, dominant_magnitude);'''
assert old in s; s=s.replace(old,new)
old='''void add_residual_modes(const DecayWindow& w, double fs, TimeFit& tf) {'''
new='''void add_residual_modes(const DecayWindow& w, double fs, double dominant_magnitude, TimeFit& tf) {'''
assert old in s; s=s.replace(old,new)
old='''residual_mode_hz(w, fs, tf.result, tf.options);'''
new='''residual_mode_hz(w, fs, tf.result, tf.options, dominant_magnitude);'''
assert old in s; s=s.replace(old,new)
old='''add_residual_modes(w, fs, tf);'''
new='''add_residual_modes(w, fs, modes.dominant_magnitude, tf);'''
assert old in s; s=s.replace(old,new)
open(p,'w').write(s)
p='lib/src/pipeline/decay_stages.hpp'
s=open(p).read()
old='''  double harmonic = 0.0;         ///< order of a harmonic of f_d in the spectrum (0: none)'''
new='''  double harmonic = 0.0;         ///< order of a harmonic of f_d in the spectrum (0: none)
  /// The dominant spectral peak's magnitude (a harmonic stands far below it; +inf: unknown).
  double dominant_magnitude = std::numeric_limits<double>::infinity();'''
assert old in s; s=s.replace(old,new)
if '#include <limits>' not in s:
    s=s.replace('#include <vector>','#include <limits>\n#include <vector>',1)
open(p,'w').write(s)
