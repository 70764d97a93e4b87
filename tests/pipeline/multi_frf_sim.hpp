// A seeded multi-FRF test for the tests: several FRFs of one structure (simulate_frf, THEORY.md
// section 4: one pole, each FRF its own residue, noise level and seed), written as an analyser
// exports them: a CSV table "freq_hz,H1_re,H1_im,H2_re,..." and a universal file with one
// dataset-58 block per FRF (response node k+2, direction +Z, reference 1:+Z).
#pragma once

#include <complex>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sdofid/core/record.hpp"
#include "sdofid/io/uff.hpp"
#include "sdofid/model/simulate.hpp"

namespace sdofid::testing {

/// One FRF of the test: its pole (normally the shared one), residue and noise std.
struct MultiFrfChannel {
  double fn = 100.0, zeta = 0.01;
  std::complex<double> gain = 1.0;
  double noise_std = 0.0;
  /// A second mode of this FRF (gain 0: none).
  double fn2 = 0.0, zeta2 = 0.01;
  std::complex<double> gain2 = 0.0;
};

struct MultiFrfTest {
  std::vector<MultiFrfChannel> channels;
  double f_max_hz = 200.0;
  std::size_t lines = 801;  ///< from 0 Hz (a DC line, as analysers write) to f_max_hz
  std::uint64_t seed = 1;
};

/// The FRFs, named H1, H2, ... (receptance shapes; noise drawn per FRF from seed + k).
inline std::vector<FrfRecord> multi_frf_records(const MultiFrfTest& t) {
  std::vector<FrfRecord> out;
  for (std::size_t k = 0; k < t.channels.size(); ++k) {
    const MultiFrfChannel& c = t.channels[k];
    FrfSimulation s;
    s.natural_frequency_hz = c.fn;
    s.damping_ratio = c.zeta;
    s.gain = c.gain;
    s.min_frequency_hz = 0.0;
    s.max_frequency_hz = t.f_max_hz;
    s.lines = t.lines;
    s.noise_std = c.noise_std;
    s.seed = t.seed + k;
    s.name = "H" + std::to_string(k + 1);
    FrfRecord r = simulate_frf(s);
    if (c.gain2 != std::complex<double>(0.0)) {
      for (std::size_t j = 0; j < r.size(); ++j)
        r.response[j] += c.gain2 * frf_shape(FrfModel::kReceptance, r.frequency_hz[j] / c.fn2, c.zeta2);
    }
    out.push_back(std::move(r));
  }
  return out;
}

/// The FRFs as one CSV table.
inline void write_multi_frf_csv(const std::vector<FrfRecord>& frfs, const std::filesystem::path& path) {
  std::ofstream o(path);
  o.precision(10);
  o << "freq_hz";
  for (const FrfRecord& r : frfs) o << "," << r.name << "_re," << r.name << "_im";
  o << "\n";
  for (std::size_t j = 0; j < frfs.front().size(); ++j) {
    o << frfs.front().frequency_hz[j];
    for (const FrfRecord& r : frfs) o << "," << r.response[j].real() << "," << r.response[j].imag();
    o << "\n";
  }
}

/// The FRFs as dataset-58 blocks (complex double, displacement over force).
inline bool write_multi_frf_uff(const std::vector<FrfRecord>& frfs, const std::filesystem::path& path,
                                bool binary = false) {
  std::vector<UffFunction> blocks;
  for (std::size_t k = 0; k < frfs.size(); ++k) {
    UffFunction f;
    f.id_lines[0] = frfs[k].name;
    f.function_type = kUffFrequencyResponse;
    f.response_entity = "Point";
    f.response_node = static_cast<int>(k) + 2;
    f.response_direction = 3;
    f.reference_entity = "Point";
    f.reference_node = 1;
    f.reference_direction = 3;
    f.ordinate_data_type = 6;
    f.abscissa_start = frfs[k].frequency_hz.front();
    f.abscissa_increment = frfs[k].frequency_hz[1] - frfs[k].frequency_hz[0];
    f.abscissa = {kUffSpecFrequency, 0, 0, 0, "Frequency", "Hz"};
    f.ordinate = {kUffSpecDisplacement, 1, 0, 0, "Displacement", "m"};
    f.denominator = {kUffSpecExcitationForce, 0, 1, 0, "Force", "N"};
    f.values = frfs[k].response;
    blocks.push_back(std::move(f));
  }
  return write_uff58(path, blocks, binary).has_value();
}

}  // namespace sdofid::testing
