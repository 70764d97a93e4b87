// Private: what kind of record a path names, by its extension and first bytes.
#pragma once

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

#include "sdofid/io/uff.hpp"

namespace sdofid::detail {

/// The extension of `p` in lower case, with its dot (".csv"); empty when it has none.
inline std::string lower_extension(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

/// True when `p` is to be read as a universal file: a .uff or .unv extension, or content that
/// starts like one (looks_like_uff), whatever the extension.
inline bool is_uff_file(const std::filesystem::path& p) {
  const std::string e = lower_extension(p);
  return e == ".uff" || e == ".unv" || looks_like_uff(p);
}

}  // namespace sdofid::detail
