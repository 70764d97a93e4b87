// sdofid-make-samples: writes the seeded synthetic sample records of this directory.
//
//     build/sample_records/sdofid-make-samples sample_records
//
// Every record <name>.csv gets a sidecar <name>.truth.json with the true f_n and zeta, the
// sample rate, the noise, the seed, what the record is and its Cramer-Rao bound. The output
// is deterministic (byte-identical on every run); files are written atomically (temporary
// file, then rename).
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "sdofid/model/crlb.hpp"
#include "sdofid/model/oscillator.hpp"
#include "sdofid/core/record.hpp"
#include "sdofid/model/simulate.hpp"

namespace {

namespace fs = std::filesystem;
using sdofid::kTwoPi;

std::string num(double x, int digits = 9) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

// Writes `text` to dir/name via a temporary file and a rename.
bool write_atomically(const fs::path& dir, const std::string& name, const std::string& text) {
  const fs::path target = dir / name;
  const fs::path tmp = dir / (name + ".tmp");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      std::cerr << "sdofid-make-samples: cannot write " << tmp.string() << "\n";
      return false;
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    std::cerr << "sdofid-make-samples: cannot rename " << tmp.string() << " to " << target.string()
              << ": " << ec.message() << "\n";
    fs::remove(tmp, ec);
    return false;
  }
  std::cout << target.string() << " (" << text.size() << " bytes)\n";
  return true;
}

std::string csv_of(const std::vector<std::string>& header,
                   const std::vector<const std::vector<double>*>& columns) {
  std::string out;
  for (std::size_t c = 0; c < header.size(); ++c) out += (c ? "," : "") + header[c];
  out += "\n";
  const std::size_t rows = columns.front()->size();
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (c) out += ",";
      out += num((*columns[c])[r]);
    }
    out += "\n";
  }
  return out;
}

// A tiny ordered JSON object writer (values already formatted).
class Json {
 public:
  Json& str(std::string_view key, std::string_view value) {
    std::string v = "\"";
    for (char ch : value) {
      if (ch == '"' || ch == '\\') v += '\\';
      v += ch;
    }
    return raw(key, v + "\"");
  }
  Json& number(std::string_view key, double value) { return raw(key, num(value, 12)); }
  Json& integer(std::string_view key, unsigned long long value) {
    return raw(key, std::to_string(value));
  }
  Json& boolean(std::string_view key, bool value) { return raw(key, value ? "true" : "false"); }
  Json& strings(std::string_view key, const std::vector<std::string>& values) {
    std::string v = "[";
    for (std::size_t i = 0; i < values.size(); ++i) v += (i ? ", \"" : "\"") + values[i] + "\"";
    return raw(key, v + "]");
  }
  Json& object(std::string_view key, const Json& value) { return raw(key, value.text(2)); }
  Json& raw(std::string_view key, const std::string& value) {
    items_.push_back("\"" + std::string(key) + "\": " + value);
    return *this;
  }
  std::string text(int indent = 0) const {
    const std::string pad(static_cast<std::size_t>(indent) + 2, ' ');
    std::string out = "{\n";
    for (std::size_t i = 0; i < items_.size(); ++i) {
      out += pad + items_[i] + (i + 1 < items_.size() ? ",\n" : "\n");
    }
    return out + std::string(static_cast<std::size_t>(indent), ' ') + "}";
  }

 private:
  std::vector<std::string> items_;
};

Json crlb_json(const sdofid::CrlbResult& r, std::string_view assumptions) {
  Json j;
  j.number("std_fn_hz", r.std_fn_hz)
      .number("std_zeta", r.std_zeta)
      .number("rel_fn", r.rel_fn)
      .number("rel_zeta", r.rel_zeta)
      .boolean("valid", r.valid)
      .str("assumptions", assumptions);
  return j;
}

std::string quantity_name(sdofid::Quantity q) {
  switch (q) {
    case sdofid::Quantity::kDisplacement:
      return "displacement";
    case sdofid::Quantity::kVelocity:
      return "velocity";
    case sdofid::Quantity::kAcceleration:
      return "acceleration";
  }
  return "displacement";
}

struct DecaySample {
  std::string name;
  std::string description;
  sdofid::DecaySimulation sim;
  double snr_db;
};

bool write_decay(const fs::path& dir, DecaySample d) {
  d.sim.noise_std = d.sim.amplitude * std::pow(10.0, -d.snr_db / 20.0);
  const sdofid::TimeRecord rec = sdofid::simulate_free_decay(d.sim);
  if (rec.size() == 0) return false;
  std::vector<std::string> header{"time_s"};
  std::vector<const std::vector<double>*> cols{&rec.time_s};
  for (const auto& ch : rec.channels) {
    header.push_back(ch.name);
    cols.push_back(&ch.values);
  }
  const sdofid::DecayCrlbInput ci = sdofid::decay_crlb_input(d.sim);
  const sdofid::CrlbResult bound = sdofid::crlb_free_decay(ci);
  Json j;
  j.str("name", d.name)
      .str("file", d.name + ".csv")
      .str("kind", "free_decay")
      .str("description", d.description)
      .strings("columns", header)
      .str("response_column", rec.channels.back().name)
      .number("natural_frequency_hz", d.sim.natural_frequency_hz)
      .number("damping_ratio", d.sim.damping_ratio)
      .number("damped_frequency_hz",
              sdofid::damped_frequency_hz(d.sim.natural_frequency_hz, d.sim.damping_ratio))
      .number("sample_rate_hz", d.sim.sample_rate_hz)
      .integer("samples", rec.size())
      .integer("pretrigger_samples", d.sim.pretrigger_samples)
      .number("release_time_s",
              static_cast<double>(d.sim.pretrigger_samples) / d.sim.sample_rate_hz)
      .str("quantity", quantity_name(d.sim.quantity))
      .number("amplitude", d.sim.amplitude)
      .number("displacement_phase_rad", d.sim.phase_rad)
      .number("record_phase_rad", ci.phase_rad)
      .number("offset", d.sim.offset)
      .number("drift_per_s", d.sim.drift_per_s)
      .number("noise_std", d.sim.noise_std)
      .number("snr_db", d.snr_db)
      .str("snr_definition", "20 log10(amplitude / noise_std), amplitude = initial envelope")
      .integer("seed", d.sim.seed)
      .str("generator", "sdofid::simulate_free_decay (lib/src/simulate.cpp), make_samples.cpp")
      .object("crlb", crlb_json(bound,
                                "free decay from the release, amplitude, phase and offset "
                                "unknown (sdofid::crlb_free_decay)"));
  if (d.sim.excitation) {
    j.str("excitation_column", d.sim.excitation->name)
        .number("excitation_peak", d.sim.excitation->peak)
        .integer("excitation_pulse_samples", d.sim.excitation->pulse_samples)
        .number("excitation_noise_std", d.sim.excitation->noise_std);
  }
  return write_atomically(dir, d.name + ".csv", csv_of(header, cols)) &&
         write_atomically(dir, d.name + ".truth.json", j.text() + "\n");
}

struct FrfSample {
  std::string name;
  std::string description;
  sdofid::FrfSimulation sim;
  double snr_db;  // 20 log10(max |H| / std(Re E)), crlb.py's FRF convention
  bool magnitude_phase;
};

bool write_frf(const fs::path& dir, FrfSample d) {
  sdofid::FrfSimulation clean = d.sim;
  clean.noise_std = 0.0;
  double peak = 0.0;
  for (const auto& h : sdofid::simulate_frf(clean).response) peak = std::max(peak, std::abs(h));
  d.sim.noise_std = std::sqrt(2.0) * peak * std::pow(10.0, -d.snr_db / 20.0);  // total
  const sdofid::FrfRecord rec = sdofid::simulate_frf(d.sim);
  if (rec.size() == 0) return false;
  std::vector<double> a(rec.size()), b(rec.size());
  for (std::size_t j = 0; j < rec.size(); ++j) {
    if (d.magnitude_phase) {
      a[j] = std::abs(rec.response[j]);
      b[j] = std::arg(rec.response[j]) * 360.0 / kTwoPi;
    } else {
      a[j] = rec.response[j].real();
      b[j] = rec.response[j].imag();
    }
  }
  std::vector<std::string> header{"frequency_hz"};
  if (d.magnitude_phase) {
    header.insert(header.end(), {"magnitude", "phase_deg"});
  } else {
    header.insert(header.end(), {rec.name + "_re", rec.name + "_im"});
  }
  std::vector<const std::vector<double>*> cols{&rec.frequency_hz, &a, &b};
  if (!rec.coherence.empty()) {
    header.push_back("coherence");
    cols.push_back(&rec.coherence);
  }
  const sdofid::CrlbResult bound = sdofid::crlb_frf(sdofid::frf_crlb_input(d.sim));
  Json j;
  j.str("name", d.name)
      .str("file", d.name + ".csv")
      .str("kind", "frf")
      .str("description", d.description)
      .strings("columns", header)
      .str("form", d.magnitude_phase ? "magnitude_phase_deg" : "re_im")
      .str("model", std::string(sdofid::to_string(d.sim.model)))
      .number("natural_frequency_hz", d.sim.natural_frequency_hz)
      .number("damping_ratio", d.sim.damping_ratio)
      .number("gain_re", d.sim.gain.real())
      .number("gain_im", d.sim.gain.imag())
      .str("gain_meaning", "H(f) = gain * frf_shape(model, f / f_n, zeta) (THEORY.md section 4)")
      .integer("lines", rec.size())
      .number("min_frequency_hz", rec.frequency_hz.front())
      .number("max_frequency_hz", rec.frequency_hz.back())
      .str("spacing", d.sim.spacing == sdofid::LineSpacing::kUniform ? "uniform" : "logarithmic")
      .number("noise_std", d.sim.noise_std)
      .str("noise_convention",
           "circular complex Gaussian, E|E|^2 = noise_std^2 (each part noise_std / sqrt 2)")
      .number("snr_db", d.snr_db)
      .str("snr_definition", "20 log10(max |H| / std(Re E)) (crlb.py)")
      .boolean("coherence", d.sim.coherence)
      .integer("seed", d.sim.seed)
      .str("generator", "sdofid::simulate_frf (lib/src/simulate.cpp), make_samples.cpp")
      .object("crlb", crlb_json(bound, "complex gain unknown (sdofid::crlb_frf)"));
  return write_atomically(dir, d.name + ".csv", csv_of(header, cols)) &&
         write_atomically(dir, d.name + ".truth.json", j.text() + "\n");
}

double rms(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v * v;
  return std::sqrt(s / static_cast<double>(x.size()));
}

bool write_sweep(const fs::path& dir, const std::string& name, const std::string& description,
                 sdofid::SweepSimulation sim, double input_snr_db, double output_snr_db) {
  sdofid::SweepSimulation clean = sim;
  clean.input_noise_std = clean.output_noise_std = 0.0;
  const sdofid::TimeRecord c = sdofid::simulate_sweep(clean);
  if (c.size() == 0) return false;
  sim.input_noise_std = rms(c.channels[0].values) * std::pow(10.0, -input_snr_db / 20.0);
  sim.output_noise_std = rms(c.channels[1].values) * std::pow(10.0, -output_snr_db / 20.0);
  const sdofid::TimeRecord rec = sdofid::simulate_sweep(sim);
  const std::vector<std::string> header{"time_s", rec.channels[0].name, rec.channels[1].name};
  Json j;
  j.str("name", name)
      .str("file", name + ".csv")
      .str("kind", "sweep")
      .str("description", description)
      .strings("columns", header)
      .str("input_column", rec.channels[0].name)
      .str("output_column", rec.channels[1].name)
      .str("model", std::string(sdofid::to_string(sim.model)))
      .number("natural_frequency_hz", sim.natural_frequency_hz)
      .number("damping_ratio", sim.damping_ratio)
      .number("gain", sim.gain)
      .str("gain_meaning", "output / input = gain * frf_shape(model, f / f_n, zeta)")
      .number("sample_rate_hz", sim.sample_rate_hz)
      .integer("samples", rec.size())
      .number("start_frequency_hz", sim.start_frequency_hz)
      .number("end_frequency_hz", sim.end_frequency_hz)
      .number("duration_s", sim.duration_s)
      .str("law", sim.law == sdofid::SweepLaw::kLinear ? "linear" : "logarithmic")
      .number("input_amplitude", sim.input_amplitude)
      .number("input_noise_std", sim.input_noise_std)
      .number("output_noise_std", sim.output_noise_std)
      .number("input_snr_db", input_snr_db)
      .number("output_snr_db", output_snr_db)
      .str("snr_definition", "20 log10(rms(noise-free channel) / noise_std), per channel")
      .integer("seed", sim.seed)
      .str("generator",
           "sdofid::simulate_sweep (lib/src/simulate.cpp: RK4, 16 steps per sample, from rest "
           "at t = 0), make_samples.cpp");
  return write_atomically(
             dir, name + ".csv",
             csv_of(header, {&rec.time_s, &rec.channels[0].values, &rec.channels[1].values})) &&
         write_atomically(dir, name + ".truth.json", j.text() + "\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 || std::string_view(argv[1]) == "--help" || std::string_view(argv[1]) == "-h") {
    std::cerr << "usage: sdofid-make-samples <output directory>\n"
                 "Writes the seeded synthetic sample records (CSV + .truth.json).\n";
    return argc == 2 ? 0 : 2;
  }
  const fs::path dir = argv[1];
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) {
    std::cerr << "sdofid-make-samples: " << dir.string() << " is not a directory\n";
    return 3;
  }
  using sdofid::Quantity;
  bool ok = true;

  {  // lightly damped, 30 dB, accelerometer
    sdofid::DecaySimulation s;
    s.natural_frequency_hz = 12.5;
    s.damping_ratio = 0.01;
    s.sample_rate_hz = 500.0;
    s.samples = 3000;
    s.amplitude = 1.0;
    s.quantity = Quantity::kAcceleration;
    s.seed = 101;
    ok &= write_decay(dir, {"decay_light",
                            "lightly damped free decay (zeta 0.01, down to 1 % by the end of "
                            "the 6 s), acceleration, 30 dB",
                            s, 30.0});
  }
  {  // heavily damped, velocity
    sdofid::DecaySimulation s;
    s.natural_frequency_hz = 8.0;
    s.damping_ratio = 0.2;
    s.sample_rate_hz = 400.0;
    s.samples = 400;
    s.amplitude = 0.5;
    s.phase_rad = 0.3;
    s.quantity = Quantity::kVelocity;
    s.offset = 0.02;
    s.seed = 102;
    ok &= write_decay(
        dir, {"decay_heavy", "heavily damped free decay (zeta 0.2), velocity, small offset, 40 dB",
              s, 40.0});
  }
  {  // over-damped, displacement released from rest
    sdofid::DecaySimulation s;
    s.natural_frequency_hz = 4.0;
    s.damping_ratio = 1.6;
    s.sample_rate_hz = 400.0;
    s.samples = 600;
    s.amplitude = 2e-3;
    s.phase_rad = 0.0;
    s.quantity = Quantity::kDisplacement;
    s.seed = 103;
    ok &= write_decay(dir, {"decay_overdamped",
                            "over-damped return (zeta 1.6) after release from rest at 2 mm, "
                            "displacement, 45 dB",
                            s, 45.0});
  }
  {  // impact test: excitation and response channels
    sdofid::DecaySimulation s;
    s.natural_frequency_hz = 40.0;
    s.damping_ratio = 0.02;
    s.sample_rate_hz = 1000.0;
    s.samples = 2000;
    s.pretrigger_samples = 100;
    s.amplitude = 5.0;
    s.phase_rad = -kTwoPi / 4.0;  // x = exp(-alpha t) sin(w_d t): an impulse from rest
    s.quantity = Quantity::kAcceleration;
    s.offset = 0.05;
    s.excitation = sdofid::ImpactChannel{"excitation", 100.0, 3, 0.0, 0.2};
    s.channel_name = "response";
    s.seed = 104;
    ok &= write_decay(dir, {"decay_two_channel",
                            "impact test: hammer pulse (excitation) at 0.1 s and the "
                            "acceleration response (zeta 0.02), 100 pre-trigger samples, 35 dB",
                            s, 35.0});
  }
  {  // receptance, magnitude and phase
    sdofid::FrfSimulation s;
    s.natural_frequency_hz = 50.0;
    s.damping_ratio = 0.02;
    s.model = sdofid::FrfModel::kReceptance;
    s.gain = 1.0 / 2.0e4;  // 1 / k, k = 20 kN/m
    s.min_frequency_hz = 20.0;
    s.max_frequency_hz = 80.0;
    s.lines = 400;
    s.seed = 105;
    ok &= write_frf(dir, {"frf_receptance",
                          "receptance X/F of a 20 kN/m oscillator (m/N), magnitude and phase in "
                          "degrees, 400 uniform lines, 35 dB at the peak",
                          s, 35.0, true});
  }
  {  // accelerance, real/imaginary, log-spaced, coherence
    sdofid::FrfSimulation s;
    s.natural_frequency_hz = 80.0;
    s.damping_ratio = 0.05;
    s.model = sdofid::FrfModel::kAccelerance;
    s.gain = 2.0;  // w_n^2 / k = 1 / m, m = 0.5 kg
    s.min_frequency_hz = 10.0;
    s.max_frequency_hz = 500.0;
    s.lines = 300;
    s.spacing = sdofid::LineSpacing::kLogarithmic;
    s.coherence = true;
    s.seed = 106;
    ok &= write_frf(dir, {"frf_accelerance_reim",
                          "accelerance A/F of a 0.5 kg oscillator ((m/s^2)/N), real and "
                          "imaginary parts with coherence, 300 log-spaced lines, 30 dB at the "
                          "peak",
                          s, 30.0, false});
  }
  {  // swept sine, force -> acceleration
    sdofid::SweepSimulation s;
    s.natural_frequency_hz = 20.0;
    s.damping_ratio = 0.04;
    s.model = sdofid::FrfModel::kAccelerance;
    s.gain = 2.0;  // 1 / m
    s.start_frequency_hz = 5.0;
    s.end_frequency_hz = 45.0;
    s.duration_s = 8.0;
    s.sample_rate_hz = 400.0;
    s.law = sdofid::SweepLaw::kLinear;
    s.input_amplitude = 10.0;
    s.seed = 107;
    ok &= write_sweep(dir, "sweep_force_acc",
                      "linear swept-sine force 5-45 Hz over 8 s on a 0.5 kg oscillator and its "
                      "acceleration, noise on both channels",
                      s, 40.0, 35.0);
  }
  return ok ? 0 : 1;
}
