// The format loaders behind one entry (io/loaders.hpp).
#include "io/loaders.hpp"

#include <utility>

#include "sdofid/io/lvm.hpp"
#include "sdofid/io/mat.hpp"
#include "sdofid/io/sound.hpp"

namespace sdofid::detail {

bool is_loader_file(const std::filesystem::path& p) {
  return is_sound_file(p) || is_lvm_file(p) || is_mat_file(p);
}

std::optional<Expected<LoadedRecord>> read_with_loader(const std::filesystem::path& p,
                                                       const LoaderOptions& o) {
  if (is_sound_file(p)) {
    auto sound = read_sound(p);
    if (!sound) return std::unexpected(sound.error());
    std::string what = sound->describe();
    return LoadedRecord{std::move(sound->record), std::move(what), "the sound file's header"};
  }
  if (is_lvm_file(p)) {
    auto lvm = read_lvm(p);
    if (!lvm) return std::unexpected(lvm.error());
    std::string what = lvm->describe();
    return LoadedRecord{std::move(lvm->record), std::move(what), "the LabVIEW header's Delta_X"};
  }
  if (is_mat_file(p)) {
    auto mat = read_mat(p, MatOptions{o.variable, o.sample_rate_hz});
    if (!mat) return std::unexpected(mat.error());
    std::string what = mat->describe();
    std::string by = mat->rate_stated ? "the MAT-file's " + mat->time_from : std::string();
    return LoadedRecord{std::move(mat->record), std::move(what), std::move(by)};
  }
  return std::nullopt;
}

}  // namespace sdofid::detail
