// NI LabVIEW measurement files (.lvm, text) as time records.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "sdofid/core/error.hpp"
#include "sdofid/core/record.hpp"

namespace sdofid {

/// A .lvm file read as a time record, with what its header blocks said.
struct LvmRecord {
  TimeRecord record;        ///< t = X0 + n Delta_X from the segment header; names and units
  std::size_t segments = 1; ///< data segments in the file (only the first is read)
  /// One sentence for the report: channels, sample interval, units, segments left out.
  [[nodiscard]] std::string describe() const;
};

/// True when `p` names a LabVIEW measurement file: a .lvm extension (any case).
[[nodiscard]] bool is_lvm_file(const std::filesystem::path& p);

/// Parses LabVIEW measurement text (Writer_Version 2 layout): the file header block (its
/// Separator Tab or Comma, Decimal_Separator, X_Columns No/One/Multi) up to
/// ***End_of_Header***, the first segment's header (Channels, Delta_X per channel,
/// Y_Unit_Label, X0) up to the next ***End_of_Header***, the column-name line (X_Value, the
/// channel names, an optional Comment) and its data rows, up to the next segment or the end.
/// The X columns are left out (the header's X0 and Delta_X give the time). Errors
/// (kMalformedInput, with the line and column): no "LabVIEW Measurement" first line, a header
/// block without its end, no positive Delta_X, channels with different Delta_X, a row with
/// too few fields or a cell that is not a number, fewer than two rows.
[[nodiscard]] Expected<LvmRecord> parse_lvm(std::string_view text, const std::string& source = {});

/// Reads and parses a .lvm file (kIo when it cannot be read).
[[nodiscard]] Expected<LvmRecord> read_lvm(const std::filesystem::path& path);

}  // namespace sdofid
