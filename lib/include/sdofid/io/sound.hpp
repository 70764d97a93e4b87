// Sound files (WAV, FLAC, AIFF, Ogg, ...) as time records, read by libsndfile.
#pragma once

#include <filesystem>
#include <string>

#include "sdofid/core/error.hpp"
#include "sdofid/core/record.hpp"

namespace sdofid {

/// A sound file read as a time record, with what its header says about the samples.
struct SoundRecord {
  TimeRecord record;      ///< sample rate from the header, channels ch1, ch2, ...; t = n / fs
  std::string container;  ///< libsndfile's name of the file type, e.g. "WAV (Microsoft)"
  std::string encoding;   ///< libsndfile's name of the sample encoding, e.g. "Signed 16 bit PCM"
  int pcm_bits = 0;       ///< bits of integer PCM samples; 0 for float and compressed encodings
  /// Integer PCM is scaled to +-1: a sample of c counts reads c / 2^(pcm_bits - 1). 0 when the
  /// samples are stored as floating point (values as stored).
  double full_scale_counts = 0.0;

  /// One sentence for the report: the file type, encoding, channels, rate and the scaling.
  [[nodiscard]] std::string describe() const;
};

/// True when `p` names a sound file by its extension (.wav, .flac, .ogg, .oga, .aif, .aiff,
/// .aifc, .au, .snd, .caf, .w64, .rf64; any case).
[[nodiscard]] bool is_sound_file(const std::filesystem::path& p);

/// Reads a sound file with libsndfile: every frame, every channel, as doubles (integer PCM
/// normalised to +-1, libsndfile's default). Errors: kIo when the file cannot be opened for
/// reading; kMalformedInput when libsndfile cannot parse it (its reason in the message), when
/// the header states no sample rate, when it holds fewer than 2 frames or more than 2^28
/// samples, or a sample that is not finite (the frame and channel named).
[[nodiscard]] Expected<SoundRecord> read_sound(const std::filesystem::path& path);

}  // namespace sdofid
