// sdofid: identification of single-degree-of-freedom oscillators.
#pragma once

#include <cstddef>
#include <expected>
#include <string>

namespace sdofid {

/// What went wrong, coarse enough to choose a process exit code from.
enum class ErrorCode : int {
  kInvalidArgument = 1,  ///< an option or argument is out of range or inconsistent
  kIo,                   ///< the file cannot be opened or read (missing, a directory, ...)
  kMalformedInput,       ///< the file was read but its contents are not a valid record
  kNotIdentifiable,      ///< the record is valid but holds no identifiable resonance
  kInternal,             ///< a bug: an unexpected failure inside the library
};

/// A returned error: the library never throws past its API and never aborts on bad data.
struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;   ///< what is wrong, in one sentence, without the location
  std::string file;      ///< the file it concerns, or empty
  std::size_t line = 0;  ///< 1-based line of the file, 0 when not applicable
  std::size_t column = 0;  ///< 1-based column (field) number, 0 when not applicable

  /// "file:line:column: message" with the parts that apply.
  [[nodiscard]] std::string to_string() const;
};

template <class T>
using Expected = std::expected<T, Error>;

/// Convenience constructor for an unexpected Error.
[[nodiscard]] inline std::unexpected<Error> make_error(ErrorCode code, std::string message,
                                                       std::string file = {}, std::size_t line = 0,
                                                       std::size_t column = 0) {
  return std::unexpected<Error>(
      Error{code, std::move(message), std::move(file), line, column});
}

/// Process exit codes used by the sdof-id command line (documented in README.md).
enum class ExitCode : int {
  kOk = 0,
  kInternal = 1,         ///< an unexpected failure (please report it)
  kUsage = 2,            ///< bad command line
  kIo = 3,               ///< input cannot be read
  kMalformedInput = 4,   ///< input is not a valid record
  kNotIdentifiable = 5,  ///< valid record, no identifiable oscillator in it
  kSuspect = 6,          ///< identified, but the result is suspect (Status::kSuspect)
};

/// The exit code that goes with an error code.
[[nodiscard]] ExitCode exit_code_for(ErrorCode code) noexcept;

}  // namespace sdofid
