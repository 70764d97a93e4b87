#include "sdofid/model/crlb.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sdofid/model/oscillator.hpp"

namespace sdofid {
namespace {

constexpr double kPi = kTwoPi / 2.0;

// ---------------------------------------------------------------------------------------------
// Cross-check against the reference implementation, /work/shared/crlb.py (THEORY.md section 7). The
// C++ side defines every case and writes a small script that evaluates crlb.py on it.

struct DecayCase {
  const char* label;
  double fn, zeta, amplitude, phase, fs;
  std::size_t n;
  double sigma;
  bool offset_unknown;
  double t0;
};

const std::vector<DecayCase>& decay_cases() {
  static const std::vector<DecayCase> cases = {
      {"light", 5.0, 0.02, 1.0, 0.3, 200.0, 4000, 0.1, true, 0.0},
      {"light, offset known", 5.0, 0.02, 1.0, 0.3, 200.0, 4000, 0.1, false, 0.0},
      {"very light, short", 85.0, 0.001, 2.0, -2.0, 1200.0, 600, 0.05, true, 0.0},
      {"heavy", 10.0, 0.3, 2.0, -1.0, 500.0, 300, 0.01, true, 0.0},
      {"heavy, offset known", 10.0, 0.3, 2.0, -1.0, 500.0, 300, 0.01, false, 0.0},
      {"zeta 0.9999", 3.0, 0.9999, 1.0, 0.2, 300.0, 900, 0.0056, true, 0.0},
      {"zeta 1", 3.0, 1.0, 1.0, 0.2, 300.0, 900, 0.0056, true, 0.0},
      {"zeta 1, offset known", 3.0, 1.0, 1.0, 0.0, 300.0, 900, 0.0056, false, 0.0},
      {"zeta 1.0001", 3.0, 1.0001, 1.0, 0.2, 300.0, 900, 0.0056, true, 0.0},
      {"zeta 1.8", 5.0, 1.8, 1.0, 0.0, 500.0, 1500, 0.0056, true, 0.0},
      {"zeta 1.8, offset known", 5.0, 1.8, 1.0, 0.7, 500.0, 1500, 0.0056, false, 0.0},
      {"undamped", 2.0, 0.0, 1.0, 0.5, 50.0, 500, 0.1, true, 0.0},
      {"late start", 5.0, 0.05, 1.0, 0.3, 100.0, 500, 0.05, true, 0.3},
  };
  return cases;
}

struct FrfCase {
  double fn, zeta,
      k;  // k: crlb.py's stiffness (receptance, mobility, accelerance)
  double fmin, fmax;
  std::size_t lines;
  const char* model;  // crlb.py name
  FrfModel cpp_model;
  const char* gain;    // "None", "True" or "False" (crlb.py gain_unknown)
  bool total;          // sigma_is == "total"
  bool per_line;       // sigma_j = s (1 + 0.5 sin j)
  double sigma = 0.0;  // filled in: 1 % of the peak |H|
};

std::vector<double> linspace(double a, double b, std::size_t n) {
  std::vector<double> f(n);
  for (std::size_t j = 0; j < n; ++j) f[j] = a + (b - a) * static_cast<double>(j) / (n - 1.0);
  return f;
}

int p_of(FrfModel m) {
  return m == FrfModel::kMobility ? 1 : m == FrfModel::kAccelerance ? 2 : 0;
}

// gain of frf_shape that reproduces crlb.py's dimensional model
std::complex<double> py_gain(const FrfCase& c) {
  if (c.cpp_model == FrfModel::kBaseRelative || c.cpp_model == FrfModel::kTransmissibility) {
    return 1.0;
  }
  return std::pow(kTwoPi * c.fn, p_of(c.cpp_model)) / c.k;
}

std::vector<FrfCase> frf_cases() {
  struct M {
    const char* py;
    FrfModel m;
  };
  const std::array<M, 5> models = {{{"receptance", FrfModel::kReceptance},
                                    {"mobility", FrfModel::kMobility},
                                    {"accelerance", FrfModel::kAccelerance},
                                    {"base_relative", FrfModel::kBaseRelative},
                                    {"transmissibility", FrfModel::kTransmissibility}}};
  std::vector<FrfCase> out;
  for (const auto& m : models) {
    for (const char* gain : {"None", "True", "False"}) {
      for (bool total : {false, true}) {
        out.push_back({10.0, 0.03, 2.0e3, 2.0, 25.0, 300, m.py, m.m, gain, total, false});
      }
    }
    out.push_back({50.0, 0.3, 5.0e4, 5.0, 150.0, 200, m.py, m.m, "None", false, true});
    out.push_back({50.0, 0.3, 5.0e4, 5.0, 150.0, 200, m.py, m.m, "False", true, true});
  }
  for (auto& c : out) {
    double peak = 0.0;
    for (double f : linspace(c.fmin, c.fmax, c.lines)) {
      peak = std::max(peak, std::abs(py_gain(c) * frf_shape(c.cpp_model, f / c.fn, c.zeta)));
    }
    c.sigma = 0.01 * peak;
  }
  return out;
}

FrfCrlbInput frf_input(const FrfCase& c) {
  FrfCrlbInput in;
  in.natural_frequency_hz = c.fn;
  in.damping_ratio = c.zeta;
  in.model = c.cpp_model;
  in.gain = py_gain(c);
  in.frequencies_hz = linspace(c.fmin, c.fmax, c.lines);
  if (c.per_line) {
    for (std::size_t j = 0; j < c.lines; ++j) {
      in.noise_std_per_line.push_back(c.sigma * (1.0 + 0.5 * std::sin(static_cast<double>(j))));
    }
  } else {
    in.noise_std = c.sigma;
  }
  in.noise_is = c.total ? FrfNoise::kTotal : FrfNoise::kComponent;
  const std::string g = c.gain;
  in.gain_treatment = g == "None"   ? FrfGain::kDefault
                      : g == "True" ? FrfGain::kUnknownReal
                                    : FrfGain::kKnown;
  return in;
}

std::string fmt(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// Runs a shell command, returns its stdout and exit status.
std::pair<std::string, int> run(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return {"", -1};
  std::array<char, 4096> buf{};
  std::size_t got;
  while ((got = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), got);
  return {out, pclose(p)};
}

struct PyBound {
  double std_fn, std_zeta, corr, cond;
};

// Evaluates crlb.py on every case; an empty vector means python3/numpy is unavailable.
std::vector<PyBound> python_bounds(const std::vector<FrfCase>& frf, std::string* why) {
  if (access("/usr/bin/python3", X_OK) != 0 ||
      run("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1").second != 0) {
    *why = "/usr/bin/python3 with numpy is not available";
    return {};
  }
  std::ostringstream s;
  s << "import sys, warnings\nimport numpy as np\nwarnings.simplefilter('ignore')\n"
    << "sys.path.insert(0, '" << SDOFID_SHARED_DIR << "')\nimport crlb\n"
    << "def out(r):\n"
       "    print('%.17g %.17g %.17g %.17g' % (r.std_fn, r.std_zeta, r.corr_fn_zeta, r.cond))\n"
    << "def d(fn, z, A, ph, fs, n, sig, off, t0):\n"
       "    out(crlb.crlb_decay(fn, z, A, ph, fs, n, sig, offset_unknown=off, t0=t0))\n"
    << "def f(fn, z, k, a, b, m, model, gain, total, per_line, sig):\n"
       "    fr = np.linspace(a, b, m)\n"
       "    s = sig * (1 + 0.5 * np.sin(np.arange(m))) if per_line else sig\n"
       "    out(crlb.crlb_frf(fn, z, k, fr, s, model, gain_unknown=gain,\n"
       "                      sigma_is='total' if total else 'component'))\n";
  auto py_bool = [](bool b) { return b ? "True" : "False"; };
  for (const auto& c : decay_cases()) {
    s << "d(" << fmt(c.fn) << ", " << fmt(c.zeta) << ", " << fmt(c.amplitude) << ", "
      << fmt(c.phase) << ", " << fmt(c.fs) << ", " << c.n << ", " << fmt(c.sigma) << ", "
      << py_bool(c.offset_unknown) << ", " << fmt(c.t0) << ")\n";
  }
  for (const auto& c : frf) {
    s << "f(" << fmt(c.fn) << ", " << fmt(c.zeta) << ", " << fmt(c.k) << ", " << fmt(c.fmin) << ", "
      << fmt(c.fmax) << ", " << c.lines << ", '" << c.model << "', " << c.gain << ", "
      << py_bool(c.total) << ", " << py_bool(c.per_line) << ", " << fmt(c.sigma) << ")\n";
  }
  const auto path = std::filesystem::temp_directory_path() /
                    ("sdofid_crlb_test_" + std::to_string(getpid()) + ".py");
  {
    std::ofstream file(path);
    file << s.str();
  }
  const auto [text, status] = run("/usr/bin/python3 '" + path.string() + "' 2>&1");
  std::filesystem::remove(path);
  if (status != 0) {
    *why = "crlb.py failed: " + text;
    return {};
  }
  std::istringstream in(text);
  std::vector<PyBound> out;
  PyBound b{};
  while (in >> b.std_fn >> b.std_zeta >> b.corr >> b.cond) out.push_back(b);
  return out;
}

void expect_rel(double got, double want, double tol, const std::string& what) {
  EXPECT_NEAR(got / want, 1.0, tol) << what << ": got " << got << ", crlb.py " << want;
}

TEST(Crlb, AgreesWithReferencePython) {
  const std::vector<FrfCase> frf = frf_cases();
  std::string why;
  const std::vector<PyBound> py = python_bounds(frf, &why);
  if (py.empty() && why.find("not available") != std::string::npos) GTEST_SKIP() << why;
  ASSERT_EQ(py.size(), decay_cases().size() + frf.size()) << why;
  std::size_t i = 0;
  for (const auto& c : decay_cases()) {
    DecayCrlbInput in;
    in.natural_frequency_hz = c.fn;
    in.damping_ratio = c.zeta;
    in.amplitude = c.amplitude;
    in.phase_rad = c.phase;
    in.sample_rate_hz = c.fs;
    in.samples = c.n;
    in.noise_std = c.sigma;
    in.offset_unknown = c.offset_unknown;
    in.start_time_s = c.t0;
    const CrlbResult r = crlb_free_decay(in);
    const PyBound& p = py[i++];
    const std::string what = std::string("decay ") + c.label;
    ASSERT_TRUE(r.valid) << what << ": " << r.note;
    EXPECT_EQ(r.parameters, c.offset_unknown ? 5u : 4u);
    expect_rel(r.std_fn_hz, p.std_fn, 1e-6, what + " std(f_n)");
    expect_rel(r.std_zeta, p.std_zeta, 1e-6, what + " std(zeta)");
    EXPECT_NEAR(r.rel_fn, r.std_fn_hz / c.fn, 1e-15 * r.rel_fn);
    // The nuisance parameterisation differs for zeta < 1 ((a, b) here, (A, phi) in crlb.py), so the
    // condition numbers differ; the correlation of (f_n, zeta) must not.
    EXPECT_NEAR(r.corr_fn_zeta, p.corr, 1e-6) << what;
    if (c.zeta >= 1.0) expect_rel(r.condition, p.cond, 1e-6, what + " condition");
  }
  for (const auto& c : frf) {
    const CrlbResult r = crlb_frf(frf_input(c));
    const PyBound& p = py[i++];
    const std::string what = std::string("FRF ") + c.model + " gain_unknown=" + c.gain +
                             (c.total ? " total" : " component") + (c.per_line ? " per-line" : "") +
                             " zeta=" + fmt(c.zeta);
    ASSERT_TRUE(r.valid) << what << ": " << r.note;
    expect_rel(r.std_fn_hz, p.std_fn, 1e-6, what + " std(f_n)");
    expect_rel(r.std_zeta, p.std_zeta, 1e-6, what + " std(zeta)");
    EXPECT_NEAR(r.corr_fn_zeta, p.corr, 1e-6) << what;
    // The gain is written k (crlb.py) or as a scale of frf_shape (here): the same Jacobian up to
    // column scaling, hence the same condition, except where the f_n column differs by a multiple
    // of H (unknown k of mobility and accelerance).
    if (p_of(c.cpp_model) == 0 || std::string(c.gain) == "False") {
      expect_rel(r.condition, p.cond, 1e-6, what + " condition");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Closed forms (THEORY.md section 7)

TEST(Crlb, DecayMatchesClosedFormAtLightDamping) {
  // crlb.py selftest 4: 50 Hz, zeta = 0.005, 20 s (decayed to e^-31), offset known.
  DecayCrlbInput in{50.0, 0.005, 1.0, 0.3, 2000.0, 40000, 0.01, false};
  const CrlbResult r = crlb_free_decay(in);
  const CrlbResult a = decay_crlb_asymptotic(50.0, 0.005, 1.0, 2000.0, 40000, 0.01);
  ASSERT_TRUE(r.valid && a.valid);
  EXPECT_NEAR(r.std_fn_hz / a.std_fn_hz, 1.0, 0.02);
  EXPECT_NEAR(r.std_zeta / a.std_zeta, 1.0, 0.02);
  // T -> infinity: std(zeta)/zeta = 4 sqrt(zeta w_n / fs) / (A / sigma), std(f_n)/f_n = std(zeta).
  const double rel_zeta = 4.0 * std::sqrt(0.005 * kTwoPi * 50.0 / 2000.0) / (1.0 / 0.01);
  EXPECT_NEAR(r.rel_zeta / rel_zeta, 1.0, 0.02);
  EXPECT_NEAR(r.rel_fn / r.std_zeta, 1.0, 0.02);
  // An unknown offset barely matters for a long oscillating decay, but never helps.
  in.offset_unknown = true;
  const CrlbResult ro = crlb_free_decay(in);
  EXPECT_GE(ro.std_zeta, r.std_zeta * (1 - 1e-12));
  EXPECT_NEAR(ro.std_zeta / r.std_zeta, 1.0, 0.01);
}

TEST(Crlb, FrfMatchesLorentzianClosedForm) {
  // crlb.py selftest 7: mobility, zeta = 0.002, df = 0.01 Hz over 80..120 Hz.
  const double fn = 100.0, zeta = 0.002, k = 1.0e4, df = 0.01;
  FrfCrlbInput in;
  in.natural_frequency_hz = fn;
  in.damping_ratio = zeta;
  in.model = FrfModel::kMobility;
  in.gain = kTwoPi * fn / k;
  double peak = 0.0;
  for (std::size_t j = 0; 80.0 + j * df < 120.0; ++j) {
    in.frequencies_hz.push_back(80.0 + j * df);
    peak = std::max(peak,
                    std::abs(in.gain * frf_shape(in.model, in.frequencies_hz.back() / fn, zeta)));
  }
  in.noise_std = peak / 1000.0;
  const CrlbResult r = crlb_frf(in);
  const CrlbResult a = frf_crlb_asymptotic(fn, zeta, df, 1000.0);
  ASSERT_TRUE(r.valid && a.valid);
  EXPECT_NEAR(r.std_fn_hz / a.std_fn_hz, 1.0, 0.03);
  EXPECT_NEAR(r.std_zeta / a.std_zeta, 1.0, 0.03);
  // Total convention: the same sigma means sqrt(2) less noise per component.
  in.noise_is = FrfNoise::kTotal;
  EXPECT_NEAR(crlb_frf(in).std_zeta * std::sqrt(2.0) / r.std_zeta, 1.0, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// FRF: every shape, against a Fisher information built independently from central differences of
// sdofid::frf_shape, and the complex-gain bound.

// Inverse of a small symmetric positive definite matrix after equilibration (Gauss-Jordan).
std::vector<std::vector<double>> inverse(std::vector<std::vector<double>> a) {
  const std::size_t n = a.size();
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = std::sqrt(a[i][i]);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) a[i][j] /= d[i] * d[j];
  }
  std::vector<std::vector<double>> inv(n, std::vector<double>(n, 0.0));
  for (std::size_t i = 0; i < n; ++i) inv[i][i] = 1.0;
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t piv = c;
    for (std::size_t r = c + 1; r < n; ++r) {
      if (std::abs(a[r][c]) > std::abs(a[piv][c])) piv = r;
    }
    std::swap(a[c], a[piv]);
    std::swap(inv[c], inv[piv]);
    const double p = a[c][c];
    for (std::size_t j = 0; j < n; ++j) {
      a[c][j] /= p;
      inv[c][j] /= p;
    }
    for (std::size_t r = 0; r < n; ++r) {
      if (r == c) continue;
      const double f = a[r][c];
      for (std::size_t j = 0; j < n; ++j) {
        a[r][j] -= f * a[c][j];
        inv[r][j] -= f * inv[c][j];
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) inv[i][j] /= d[i] * d[j];
  }
  return inv;
}

constexpr std::array<FrfModel, 9> kAllModels = {
    FrfModel::kReceptance,       FrfModel::kMobility,         FrfModel::kAccelerance,
    FrfModel::kBaseRelative,     FrfModel::kTransmissibility, FrfModel::kEccentricMass,
    FrfModel::kTransmittedForce, FrfModel::kSeismometer,      FrfModel::kAccelerometer};

// std(f_n), std(zeta) with H = g (f_n/f_n0)^p shape(f/f_n), complex gain unknown when `complex`,
// known otherwise, per-component noise sigma.
std::pair<double, double> numeric_bound(FrfModel model, double fn, double zeta,
                                        std::complex<double> g, int p, const std::vector<double>& f,
                                        double sigma, bool complex) {
  auto h = [&](double fn_, double z_, std::complex<double> g_, double fj) {
    return g_ * std::pow(fn_ / fn, p) * frf_shape(model, fj / fn_, z_);
  };
  const std::size_t np = complex ? 4 : 2;
  std::vector<std::vector<double>> j(np, std::vector<double>(np, 0.0));
  const double hf = 1e-6 * fn, hz = 1e-6 * zeta;
  for (double fj : f) {
    std::vector<std::complex<double>> d(np);
    d[0] = (h(fn + hf, zeta, g, fj) - h(fn - hf, zeta, g, fj)) / (2 * hf);
    d[1] = (h(fn, zeta + hz, g, fj) - h(fn, zeta - hz, g, fj)) / (2 * hz);
    if (complex) {
      d[2] = h(fn, zeta, 1.0, fj);
      d[3] = h(fn, zeta, std::complex<double>(0.0, 1.0), fj);
    }
    for (std::size_t a = 0; a < np; ++a) {
      for (std::size_t b = 0; b < np; ++b) j[a][b] += std::real(std::conj(d[a]) * d[b]);
    }
  }
  for (auto& row : j) {
    for (double& x : row) x /= sigma * sigma;
  }
  const auto cov = inverse(j);
  return {std::sqrt(cov[0][0]), std::sqrt(cov[1][1])};
}

TEST(Crlb, EveryFrfShapeMatchesNumericFisherInformation) {
  const double fn = 20.0;
  const std::complex<double> g(0.3, -0.8);
  for (double zeta : {0.02, 0.4}) {
    const std::vector<double> f = linspace(5.0, 60.0, 250);
    for (FrfModel m : kAllModels) {
      FrfCrlbInput in;
      in.natural_frequency_hz = fn;
      in.damping_ratio = zeta;
      in.model = m;
      in.gain = g;
      in.frequencies_hz = f;
      in.noise_std = 0.01;
      const int p = m == FrfModel::kMobility                                            ? 1
                    : (m == FrfModel::kAccelerance || m == FrfModel::kTransmittedForce) ? 2
                    : m == FrfModel::kAccelerometer                                     ? -2
                                                                                        : 0;
      const std::string what = std::string(to_string(m)) + " zeta=" + fmt(zeta);
      for (bool complex : {false, true}) {
        in.gain_treatment = complex ? FrfGain::kUnknownComplex : FrfGain::kKnown;
        const CrlbResult r = crlb_frf(in);
        ASSERT_TRUE(r.valid) << what << ": " << r.note;
        EXPECT_EQ(r.parameters, complex ? 4u : 2u);
        const auto [sf, sz] = numeric_bound(m, fn, zeta, g, complex ? 0 : p, f, 0.01, complex);
        EXPECT_NEAR(r.std_fn_hz / sf, 1.0, 1e-5) << what << (complex ? " complex" : " known");
        EXPECT_NEAR(r.std_zeta / sz, 1.0, 1e-5) << what << (complex ? " complex" : " known");
      }
    }
  }
}

TEST(Crlb, ComplexGainBoundIsAtLeastTheRealGainBound) {
  for (double zeta : {0.005, 0.05, 0.5}) {
    for (FrfModel m : kAllModels) {
      FrfCrlbInput in;
      in.natural_frequency_hz = 30.0;
      in.damping_ratio = zeta;
      in.model = m;
      in.gain = 2.5;
      in.frequencies_hz = linspace(10.0, 60.0, 400);
      in.noise_std = 0.05;
      in.gain_treatment = FrfGain::kKnown;
      const CrlbResult known = crlb_frf(in);
      in.gain_treatment = FrfGain::kUnknownReal;
      const CrlbResult real = crlb_frf(in);
      in.gain_treatment = FrfGain::kUnknownComplex;
      const CrlbResult cplx = crlb_frf(in);
      // Rotating the gain changes neither bound.
      in.gain = std::polar(2.5, 0.7);
      const CrlbResult rotated = crlb_frf(in);
      const std::string what = std::string(to_string(m)) + " zeta=" + fmt(zeta);
      ASSERT_TRUE(known.valid && real.valid && cplx.valid && rotated.valid) << what;
      // Every extra nuisance parameter can only raise the bound (Schur complement).
      EXPECT_GE(cplx.std_zeta, real.std_zeta * (1 - 1e-9)) << what;
      EXPECT_GE(cplx.std_fn_hz, real.std_fn_hz * (1 - 1e-9)) << what;
      EXPECT_NEAR(rotated.std_zeta / cplx.std_zeta, 1.0, 1e-9) << what;
      EXPECT_NEAR(rotated.std_fn_hz / cplx.std_fn_hz, 1.0, 1e-9) << what;
      if (m == FrfModel::kReceptance || m == FrfModel::kBaseRelative) {
        EXPECT_GE(real.std_zeta, known.std_zeta * (1 - 1e-9)) << what;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Bad input and non-identifiable records give valid == false, never an exception.

TEST(Crlb, InvalidInputIsReportedNotThrown) {
  const DecayCrlbInput good{5.0, 0.02, 1.0, 0.3, 200.0, 1000, 0.1};
  ASSERT_TRUE(crlb_free_decay(good).valid);
  auto bad = [&](auto change) {
    DecayCrlbInput in = good;
    change(in);
    return crlb_free_decay(in);
  };
  for (const CrlbResult& r :
       {bad([](auto& i) { i.natural_frequency_hz = 0.0; }), bad([](auto& i) { i.samples = 2; }),
        bad([](auto& i) { i.noise_std = 0.0; }), bad([](auto& i) { i.damping_ratio = -0.1; }),
        bad([](auto& i) { i.sample_rate_hz = std::nan(""); }),
        bad([](auto& i) { i.amplitude = 0.0; })}) {
    EXPECT_FALSE(r.valid);
    EXPECT_FALSE(r.note.empty());
    EXPECT_TRUE(std::isnan(r.std_fn_hz));
  }
  FrfCrlbInput f;
  f.natural_frequency_hz = 10.0;
  f.damping_ratio = 0.05;
  f.frequencies_hz = linspace(5.0, 15.0, 50);
  f.noise_std = 0.01;
  ASSERT_TRUE(crlb_frf(f).valid);
  FrfCrlbInput f2 = f;
  f2.noise_std_per_line = {0.1, 0.2};  // wrong length
  EXPECT_FALSE(crlb_frf(f2).valid);
  f2 = f;
  f2.gain = 0.0;
  EXPECT_FALSE(crlb_frf(f2).valid);
  f2 = f;
  f2.frequencies_hz = {10.0};  // one line, three unknowns
  EXPECT_FALSE(crlb_frf(f2).valid);
  f2 = f;
  f2.noise_std = -1.0;
  EXPECT_FALSE(crlb_frf(f2).valid);
}

TEST(Crlb, OverdampedDecayWithOneExponentialIsNotIdentifiable) {
  // x = exp(lambda1 t) alone (THEORY.md section 2): x'(0) = lambda1 x(0), i.e. -w_n sin(phi) =
  // lambda1 cos(phi). Then the second root has no influence: J is singular.
  const double fn = 5.0, zeta = 1.8, wn = kTwoPi * fn;
  const double lambda1 = -zeta * wn + wn * std::sqrt(zeta * zeta - 1.0);
  DecayCrlbInput in{fn, zeta, 1.0, std::atan(-lambda1 / wn), 500.0, 1500, 0.005};
  const CrlbResult r = crlb_free_decay(in);
  EXPECT_FALSE(r.valid);
  EXPECT_GT(r.condition, 1e12);
  // Released from rest both are excited and the bound is finite.
  in.phase_rad = 0.0;
  EXPECT_TRUE(crlb_free_decay(in).valid);
}

TEST(Crlb, DriftNuisanceNeverLowersTheBound) {
  for (double zeta : {0.01, 0.2, 1.5}) {
    DecayCrlbInput in{8.0, zeta, 1.0, 0.0, 400.0, 800, 0.02};
    const CrlbResult r = crlb_free_decay(in);
    in.drift_unknown = true;
    const CrlbResult rd = crlb_free_decay(in);
    ASSERT_TRUE(r.valid && rd.valid) << zeta;
    EXPECT_EQ(rd.parameters, 6u);
    EXPECT_GE(rd.std_zeta, r.std_zeta * (1 - 1e-9)) << zeta;
    EXPECT_GE(rd.std_fn_hz, r.std_fn_hz * (1 - 1e-9)) << zeta;
    // The bound is proportional to sigma.
    in.noise_std *= 3.0;
    EXPECT_NEAR(crlb_free_decay(in).std_zeta / rd.std_zeta, 3.0, 1e-9);
  }
}

}  // namespace
}  // namespace sdofid
