// Private: the format loaders that read a whole file into a time record (sound files, LabVIEW
// .lvm, MATLAB .mat), chosen by the file's extension, with what each loader says it read.
// identify_file and the batch's plot extras read such files through here alike.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "sdofid/core/error.hpp"
#include "sdofid/core/record.hpp"

namespace sdofid::detail {

/// What the loader of a file needs from the options.
struct LoaderOptions {
  std::string variable;  ///< MATLAB: the variable (or struct field) to read (`--variable`)
  std::optional<double> sample_rate_hz;  ///< `--fs`: used only where the file states no rate
};

/// A time record as a format loader read it.
struct LoadedRecord {
  TimeRecord record;
  std::string description;   ///< the loader's sentence for the report (describe())
  /// Where the sample rate came from when the file states it ("the sound file's header");
  /// empty when it came from `--fs` (so a given `--fs` does apply).
  std::string rate_stated_by;
};

/// True when `p` names a file of one of these formats (by extension: is_sound_file,
/// is_lvm_file, is_mat_file).
[[nodiscard]] bool is_loader_file(const std::filesystem::path& p);

/// Reads `p` with its format's loader. nullopt when `p` is none of these formats; else the
/// record (NaN samples left as gaps, for bridge_gaps) or the loader's error.
[[nodiscard]] std::optional<Expected<LoadedRecord>> read_with_loader(const std::filesystem::path& p,
                                                                     const LoaderOptions& o);

}  // namespace sdofid::detail
