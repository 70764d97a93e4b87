// libsdofid from C++: identify a free decay held in memory, then (optionally) a record file.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <sdofid/pipeline/api.hpp>     // identify_decay_data, identify_frf_data, identify_sweep_data
#include <sdofid/output/report.hpp>  // to_json
#include <vector>

int main(int argc, char** argv) {
  // 2 s of a free decay at 1 kHz: f_n = 12 Hz, zeta = 0.02, plus a little noise.
  const double fs = 1000.0, fn = 12.0, zeta = 0.02, wn = 2 * std::numbers::pi * fn;
  std::vector<double> x(2000);
  std::uint32_t seed = 1;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = i / fs;
    seed = seed * 1664525u + 1013904223u;  // uniform noise in [-0.005, 0.005)
    x[i] = std::exp(-zeta * wn * t) * std::cos(wn * std::sqrt(1 - zeta * zeta) * t) +
           0.01 * ((seed >> 8) / 16777216.0 - 0.5);
  }

  sdofid::DecayDataOptions options;  // defaults; e.g. options.identify.mass_kg = 0.5;
  auto id = sdofid::identify_decay_data(x, fs, options);
  if (!id) {
    std::fprintf(stderr, "error: %s\n", id.error().to_string().c_str());
    return static_cast<int>(sdofid::exit_code_for(id.error().code));
  }
  const sdofid::Estimate& r = id->recommended;
  std::printf("f_n = %.5f +- %.2g Hz, zeta = %.6f +- %.2g (%s)\n", r.natural_frequency_hz,
              r.natural_frequency_hz_std, r.damping_ratio, r.damping_ratio_std, r.method.c_str());
  if (std::abs(r.natural_frequency_hz - fn) > 0.01 || std::abs(r.damping_ratio - zeta) > 0.001)
    return 1;

  if (argc > 1) {  // a CSV or UFF record file, as `sdof-id --json FILE`
    auto file = sdofid::identify_file(argv[1], sdofid::FileOptions{});
    if (!file) {
      std::fprintf(stderr, "error: %s\n", file.error().to_string().c_str());
      return static_cast<int>(sdofid::exit_code_for(file.error().code));
    }
    std::printf("%s\n", sdofid::to_json(*file).c_str());
  }
  return 0;
}
