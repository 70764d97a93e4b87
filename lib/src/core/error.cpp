#include "sdofid/core/error.hpp"

namespace sdofid {

std::string Error::to_string() const {
  std::string out;
  if (!file.empty()) {
    out += file;
    if (line > 0) out += ":" + std::to_string(line);
    if (column > 0) out += ":" + std::to_string(column);
    out += ": ";
  } else if (line > 0) {
    out += "line " + std::to_string(line);
    if (column > 0) out += ", column " + std::to_string(column);
    out += ": ";
  }
  out += message;
  return out;
}

ExitCode exit_code_for(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::kInvalidArgument: return ExitCode::kUsage;
    case ErrorCode::kIo: return ExitCode::kIo;
    case ErrorCode::kMalformedInput: return ExitCode::kMalformedInput;
    case ErrorCode::kNotIdentifiable: return ExitCode::kNotIdentifiable;
    case ErrorCode::kInternal: break;
  }
  return ExitCode::kInternal;
}

}  // namespace sdofid
