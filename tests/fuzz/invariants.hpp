// What a successful load or identification promises (its documentation, lib/include/sdofid/),
// checked on every result a fuzz harness gets: a silent wrong value is a finding as much as a
// crash is.
#pragma once

#include <string>
#include <vector>

#include "sdofid/io/csv.hpp"
#include "sdofid/io/uff.hpp"
#include "sdofid/pipeline/identify.hpp"

namespace sdofid::fuzz {

/// Called with a description when an invariant does not hold. The default prints it and
/// aborts (libFuzzer then saves the input); the regression test records a test failure.
using ViolationHandler = void (*)(const std::string& what);
void set_violation_handler(ViolationHandler handler);
/// Reports a violation when `ok` is false.
void require(bool ok, const std::string& what);

/// Table (csv.hpp): names and columns agree in number, every column has rows() cells, every
/// cell finite, a supported delimiter, no decimal comma with ',', data lines increasing.
void check_table(const Table& table);
/// TimeRecord (record.hpp): at least two samples, time finite and strictly increasing, sample
/// rate finite, positive and (N - 1) / (t_last - t_0), jitter finite and >= 0, at least one
/// channel, every channel as long as the time axis and finite.
void check_time_record(const TimeRecord& record);
/// FrfRecord: at least one line, frequencies finite, >= 0 and strictly increasing, responses
/// finite (imaginary part 0 without phase), coherence empty or one value in [0, 1] per line.
void check_frf_record(const FrfRecord& record);
/// UffFunction as read_uff58 returns it: points, ordinate type, abscissas, 1-based index/line.
void check_uff_function(const UffFunction& function);
/// Identification: the recommended f_n finite and > 0, zeta finite; every valid estimate the
/// same; standard errors >= 0 (NaN or +inf allowed: "none" and "unbounded"); R^2 <= 1 and
/// NRMSE >= 0 when known; the window inside the record; modes finite; a non-finite std of the
/// recommended estimate explained (a note or a warning); status kSuspect only with a warning.
void check_identification(const Identification& id);

}  // namespace sdofid::fuzz
