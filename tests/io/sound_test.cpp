// read_sound and the sound-file route: WAV/FLAC written here with libsndfile from seeded
// simulated decays, read back and identified; malformed files refused with their exit code.
#include "sdofid/io/sound.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sndfile.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "sdofid/model/simulate.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid::test {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("sdofid-sound-" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

// Writes `channels` (equal lengths) at `fs_hz` in `format` (SF_FORMAT_WAV | SF_FORMAT_PCM_16,
// ...), interleaved; libsndfile converts doubles in +-1 to integer PCM.
void write_sound(const fs::path& p, const std::vector<std::vector<double>>& channels, int fs_hz,
                 int format) {
  SF_INFO info{};
  info.samplerate = fs_hz;
  info.channels = static_cast<int>(channels.size());
  info.format = format;
  SNDFILE* f = sf_open(p.c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr) << sf_strerror(nullptr);
  const std::size_t n = channels.front().size();
  std::vector<double> frames(n * channels.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t c = 0; c < channels.size(); ++c) frames[i * channels.size() + c] = channels[c][i];
  EXPECT_EQ(sf_writef_double(f, frames.data(), static_cast<sf_count_t>(n)), static_cast<sf_count_t>(n));
  sf_close(f);
}

// A decay at f_n 440 Hz, zeta 0.01, 8000 Hz, peak 0.5 of full scale, 50 dB SNR (seed 3).
DecaySimulation tone() {
  DecaySimulation s;
  s.natural_frequency_hz = 440.0;
  s.damping_ratio = 0.01;
  s.sample_rate_hz = 8000.0;
  s.samples = 4000;
  s.pretrigger_samples = 200;
  s.amplitude = 0.5;
  s.noise_std = 0.5 * std::pow(10.0, -50.0 / 20.0);
  s.seed = 3;
  return s;
}

TEST(Sound, Pcm16WavIsReadScaledToFullScaleAndIdentified) {
  TempDir d;
  const TimeRecord sim = simulate_free_decay(tone());
  const fs::path wav = d.path / "decay.wav";
  write_sound(wav, {sim.channels[0].values}, 8000, SF_FORMAT_WAV | SF_FORMAT_PCM_16);
  auto s = read_sound(wav);
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->pcm_bits, 16);
  EXPECT_EQ(s->full_scale_counts, 32768.0);
  EXPECT_DOUBLE_EQ(s->record.sample_rate_hz, 8000.0);
  ASSERT_EQ(s->record.channels.size(), 1u);
  EXPECT_EQ(s->record.channels[0].name, "ch1");
  ASSERT_EQ(s->record.size(), sim.size());
  EXPECT_DOUBLE_EQ(s->record.time_s[100], 100.0 / 8000.0);
  for (std::size_t i = 0; i < sim.size(); ++i)  // 16-bit rounding: half a count
    ASSERT_NEAR(s->record.channels[0].values[i], sim.channels[0].values[i], 1.0 / 32768.0) << i;
  EXPECT_NE(s->describe().find("1 = 32768 counts"), std::string::npos) << s->describe();

  auto id = identify_file(wav, FileOptions{});
  ASSERT_TRUE(id) << id.error().to_string();
  EXPECT_NEAR(id->recommended.natural_frequency_hz / 440.0, 1.0, 1e-3);
  EXPECT_NEAR(id->recommended.damping_ratio / 0.01, 1.0, 0.05);
  bool says_scale = false;
  for (const auto& w : id->warnings) says_scale |= w.find("scaled to +-1 full scale") != std::string::npos;
  EXPECT_TRUE(says_scale);
}

TEST(Sound, FloatStereoWavAndFlacKeepChannelsAndValues) {
  TempDir d;
  const TimeRecord sim = simulate_free_decay(tone());
  std::vector<double> flipped = sim.channels[0].values;
  for (double& v : flipped) v *= -0.5;
  const fs::path wav = d.path / "stereo.WAV", flac = d.path / "stereo.flac";
  write_sound(wav, {sim.channels[0].values, flipped}, 8000, SF_FORMAT_WAV | SF_FORMAT_FLOAT);
  write_sound(flac, {sim.channels[0].values, flipped}, 8000, SF_FORMAT_FLAC | SF_FORMAT_PCM_24);
  auto w = read_sound(wav);
  ASSERT_TRUE(w) << w.error().to_string();
  EXPECT_EQ(w->pcm_bits, 0);
  ASSERT_EQ(w->record.channels.size(), 2u);
  EXPECT_EQ(w->record.channels[1].name, "ch2");
  EXPECT_FLOAT_EQ(static_cast<float>(w->record.channels[1].values[500]),
                  static_cast<float>(flipped[500]));
  auto f = read_sound(flac);
  ASSERT_TRUE(f) << f.error().to_string();
  EXPECT_EQ(f->pcm_bits, 24);
  EXPECT_NEAR(f->record.channels[1].values[500], flipped[500], 1.0 / 8388608.0);
  // Two responses of one oscillator: the joint fit finds the tone.
  auto id = identify_file(flac, FileOptions{});
  ASSERT_TRUE(id) << id.error().to_string();
  EXPECT_NEAR(id->recommended.natural_frequency_hz / 440.0, 1.0, 1e-3);
}

TEST(Sound, MalformedFilesAreRefusedNamingTheFile) {
  TempDir d;
  const fs::path text = d.path / "not_sound.wav", empty = d.path / "empty.wav",
                 one = d.path / "one_frame.wav";
  std::ofstream(text) << "time,x\n0,1\n";
  std::ofstream(empty).flush();
  write_sound(one, {{0.25}}, 8000, SF_FORMAT_WAV | SF_FORMAT_PCM_16);
  for (const fs::path& p : {text, empty}) {
    auto r = read_sound(p);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::kMalformedInput);
    EXPECT_EQ(r.error().file, p.string());
    EXPECT_NE(r.error().message.find("not a readable sound file"), std::string::npos);
  }
  auto r1 = read_sound(one);
  ASSERT_FALSE(r1);
  EXPECT_NE(r1.error().message.find("too few samples: 1 frame"), std::string::npos)
      << r1.error().message;
  auto missing = read_sound(d.path / "missing.wav");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kIo);
}

TEST(Sound, CliReadsAWavAndRefusesAFakeOne) {
  TempDir d;
  const TimeRecord sim = simulate_free_decay(tone());
  const fs::path wav = d.path / "decay.wav", fake = d.path / "fake.wav";
  write_sound(wav, {sim.channels[0].values}, 8000, SF_FORMAT_WAV | SF_FORMAT_PCM_16);
  std::ofstream(fake) << "RIFF but not really";
  const CliRun ok = run_cli({wav.string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("read as WAV (Microsoft), Signed 16 bit PCM"), std::string::npos) << ok.out;
  const CliRun j = run_cli({wav.string(), "--json"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const auto parsed = nlohmann::json::parse(j.out, nullptr, false);
  ASSERT_FALSE(parsed.is_discarded()) << j.out;
  EXPECT_NEAR(parsed["natural_frequency_hz"].get<double>() / 440.0, 1.0, 1e-3);
  const CliRun bad = run_cli({fake.string()});
  EXPECT_EQ(bad.exit_code, 4) << bad.err;
  EXPECT_NE(bad.err.find("fake.wav: not a readable sound file"), std::string::npos) << bad.err;
  // A folder of sound files is a batch like a folder of tables.
  const CliRun batch = run_cli({d.path.string(), "--json"});
  EXPECT_EQ(batch.exit_code, 4) << batch.err;
  EXPECT_NE(batch.out.find("decay.wav"), std::string::npos) << batch.out;
}

}  // namespace
}  // namespace sdofid::test
