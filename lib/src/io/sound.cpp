// read_sound: sound files through libsndfile (issue 23, item 2), behind the TimeRecord type.
#include "sdofid/io/sound.hpp"

#include <sndfile.h>

#include <array>
#include <cmath>
#include <fstream>
#include <memory>
#include <string_view>
#include <vector>

#include "io/file_kind.hpp"
#include "output/format.hpp"

namespace sdofid {
namespace {

// The most samples (frames x channels) read: 2^28 doubles are 2 GiB, beyond any decay record.
constexpr sf_count_t kMaxSamples = sf_count_t{1} << 28;

struct SoundCloser {
  void operator()(SNDFILE* f) const noexcept { sf_close(f); }
};
using SoundHandle = std::unique_ptr<SNDFILE, SoundCloser>;

int pcm_bits_of(int format) {
  switch (format & SF_FORMAT_SUBMASK) {
    case SF_FORMAT_PCM_S8:
    case SF_FORMAT_PCM_U8: return 8;
    case SF_FORMAT_PCM_16: return 16;
    case SF_FORMAT_PCM_24: return 24;
    case SF_FORMAT_PCM_32: return 32;
    default: return 0;
  }
}

// libsndfile's name of a major or sub format (SFC_GET_FORMAT_INFO takes either).
std::string format_name(int format) {
  SF_FORMAT_INFO info{};
  info.format = format;
  if (sf_command(nullptr, SFC_GET_FORMAT_INFO, &info, sizeof info) == 0 && info.name != nullptr) {
    return info.name;
  }
  return "format 0x" + std::to_string(format);
}

// The frames as channels ch1, ch2, ... of a record at the header's sample rate.
Expected<TimeRecord> to_record(const std::vector<double>& frames, const SF_INFO& info,
                               const std::string& source) {
  TimeRecord rec;
  rec.source = source;
  rec.sample_rate_hz = static_cast<double>(info.samplerate);
  rec.time_from_sample_rate = true;
  const auto nch = static_cast<std::size_t>(info.channels);
  const std::size_t n = frames.size() / nch;
  rec.time_s.resize(n);
  for (std::size_t i = 0; i < n; ++i) rec.time_s[i] = static_cast<double>(i) / rec.sample_rate_hz;
  rec.channels.resize(nch);
  for (std::size_t c = 0; c < nch; ++c) {
    Channel& ch = rec.channels[c];
    ch.name = "ch" + std::to_string(c + 1);
    ch.file_column = c + 1;
    ch.values.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double v = frames[i * nch + c];
      if (!std::isfinite(v)) {
        return make_error(ErrorCode::kMalformedInput,
                          "sample " + std::to_string(i + 1) + " of channel " + ch.name +
                              " is not finite",
                          source);
      }
      ch.values[i] = v;
    }
  }
  return rec;
}

// The header's checks: a sample rate, at least two frames, not beyond kMaxSamples.
Expected<void> check_header(const SF_INFO& info, const std::string& source) {
  if (info.samplerate <= 0) {
    return make_error(ErrorCode::kMalformedInput, "the header states no sample rate", source);
  }
  if (info.channels <= 0 || info.frames < 2) {
    return make_error(ErrorCode::kMalformedInput,
                      "too few samples: " + std::to_string(info.frames) + " frame(s)", source);
  }
  if (info.frames > kMaxSamples / info.channels) {
    return make_error(ErrorCode::kMalformedInput,
                      "too long: " + std::to_string(info.frames) + " frames of " +
                          std::to_string(info.channels) + " channels (at most 2^28 samples)",
                      source);
  }
  return {};
}

}  // namespace

std::string SoundRecord::describe() const {
  std::string s = "read as " + container + ", " + encoding + ": " +
                  std::to_string(record.channels.size()) + " channel(s) at " +
                  detail::significant(record.sample_rate_hz, 6) + " Hz";
  if (pcm_bits > 0) {
    s += "; integer samples scaled to +-1 full scale (1 = " +
         detail::significant(full_scale_counts, 12) + " counts)";
  }
  return s;
}

bool is_sound_file(const std::filesystem::path& p) {
  static constexpr std::array<std::string_view, 12> kExtensions{
      ".wav", ".flac", ".ogg", ".oga", ".aif", ".aiff", ".aifc", ".au", ".snd", ".caf", ".w64",
      ".rf64"};
  const std::string e = detail::lower_extension(p);
  for (std::string_view k : kExtensions) {
    if (e == k) return true;
  }
  return false;
}

Expected<SoundRecord> read_sound(const std::filesystem::path& path) {
  const std::string source = path.string();
  if (!std::ifstream(path, std::ios::binary)) {
    return make_error(ErrorCode::kIo, "cannot be opened for reading", source);
  }
  SF_INFO info{};
  SoundHandle f(sf_open(path.c_str(), SFM_READ, &info));
  if (!f) {
    return make_error(ErrorCode::kMalformedInput,
                      std::string("not a readable sound file: ") + sf_strerror(nullptr), source);
  }
  if (auto ok = check_header(info, source); !ok) return std::unexpected(ok.error());
  std::vector<double> frames(static_cast<std::size_t>(info.frames * info.channels));
  const sf_count_t got = sf_readf_double(f.get(), frames.data(), info.frames);
  if (got < 2) {
    return make_error(ErrorCode::kMalformedInput,
                      "no samples could be read: " + std::string(sf_strerror(f.get())), source);
  }
  frames.resize(static_cast<std::size_t>(got * info.channels));  // a truncated data chunk
  SoundRecord out;
  out.container = format_name(info.format & SF_FORMAT_TYPEMASK);
  out.encoding = format_name(info.format & SF_FORMAT_SUBMASK);
  out.pcm_bits = pcm_bits_of(info.format);
  out.full_scale_counts = out.pcm_bits > 0 ? std::ldexp(1.0, out.pcm_bits - 1) : 0.0;
  auto rec = to_record(frames, info, source);
  if (!rec) return std::unexpected(rec.error());
  out.record = std::move(*rec);
  return out;
}

}  // namespace sdofid
