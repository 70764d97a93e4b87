"""Results as rows: the columns of identify_many and sdofid.dask.identify, one row per record
and, in long form, one per channel, mode and decay (hit) of a record that has several."""
import math

from ._sdofid import Identification

#: The columns, in order, and their dtypes (the same in every frame, empty or not, so that the
#: partitions of a Dask DataFrame agree with its meta).
COLUMNS = {
    "record": "int64",       # position of the record among the items given
    "source": "object",      # the file (or the item's name)
    "part": "object",        # 'record', or 'channel', 'mode', 'hit' (long form)
    "part_index": "int64",   # 0-based position of the channel / mode / hit (0 for 'record')
    "channel": "object",     # the analysed column(s), or the channel of a 'channel' row
    "status": "object",      # 'ok', 'suspect' or 'error'
    "kind": "object",        # 'free_decay', 'frf', 'sweep', ... ('' for an error)
    "natural_frequency_hz": "float64",
    "natural_frequency_hz_std": "float64",  # nan: none; inf: unbounded (JSON null)
    "damping_ratio": "float64",
    "damping_ratio_std": "float64",
    "method": "object",      # the recommended estimator ('' for an error)
    "model": "object",       # the FRF shape fitted ('' for decays)
    "damping_model": "object",  # 'viscous', 'coulomb', 'amplitude_dependent'
    "start_s": "float64",    # a 'hit' row: where its decay starts, in s
    "r_squared": "float64",  # of the recommended fit
    "warnings": "object",    # the record's warnings joined by WARNING_SEPARATOR
    "exit_code": "int64",    # what sdof-id exits with on the record: 0, 6 (suspect), 2-5, 1
    "error": "object",       # a failed record: the library's message (without the location)
    "error_kind": "object",  # 'invalid_argument', 'io', 'malformed_input', ...
    "error_line": "int64",   # 1-based line / column of the error in the file, 0: none
    "error_column": "int64",
}

#: Between two warnings of a record in the `warnings` column.
WARNING_SEPARATOR = "; "

_SUSPECT_EXIT_CODE = 6  # ExitCode::kSuspect (lib/include/sdofid/core/error.hpp)


def _numbers(e) -> dict:
    return {"natural_frequency_hz": e.natural_frequency_hz,
            "natural_frequency_hz_std": e.natural_frequency_hz_std,
            "damping_ratio": e.damping_ratio, "damping_ratio_std": e.damping_ratio_std}


def record_of(r: Identification, record: int = 0) -> dict:
    """The row of `r` (part 'record'): a flat dict of the COLUMNS."""
    status = r.status.name
    row = {"record": record, "source": r.source, "part": "record", "part_index": 0,
           "channel": r.channel, "status": status, "kind": r.kind, **_numbers(r.recommended),
           "method": r.method, "model": r.model, "damping_model": r.damping_model.name,
           "start_s": math.nan, "r_squared": r.fit.r_squared,
           "warnings": WARNING_SEPARATOR.join(r.warnings),
           "exit_code": _SUSPECT_EXIT_CODE if status == "suspect" else 0,
           "error": "", "error_kind": "", "error_line": 0, "error_column": 0}
    return row


def rows_of(r: Identification, record: int = 0, long: bool = True) -> list[dict]:
    """The record's row, then (long) a row per channel, per mode when there are several, and
    per hit; a part row repeats the record's columns and has its own numbers and status."""
    top = record_of(r, record)
    rows = [top]
    if not long:
        return rows
    for i, c in enumerate(r.channels):
        rows.append({**top, "part": "channel", "part_index": i, "channel": c.channel,
                     "status": c.status.name, **_numbers(c.estimate)})
    if len(r.modes) > 1:
        for i, m in enumerate(r.modes):
            rows.append({**top, "part": "mode", "part_index": i, **_numbers(m)})
    for i, h in enumerate(r.hits):
        rows.append({**top, "part": "hit", "part_index": i, "status": h.status.name,
                     "start_s": h.start_s, **_numbers(h.estimate)})
    return rows


def error_row(e, record: int, source: str) -> dict:
    """The row of a record that failed with the sdofid.Error `e`."""
    return {"record": record, "source": e.file or source, "part": "record", "part_index": 0,
            "channel": "", "status": "error", "kind": "",
            "natural_frequency_hz": math.nan, "natural_frequency_hz_std": math.nan,
            "damping_ratio": math.nan, "damping_ratio_std": math.nan, "method": "",
            "model": "", "damping_model": "", "start_s": math.nan, "r_squared": math.nan,
            "warnings": "", "exit_code": e.exit_code, "error": e.message,
            "error_kind": e.kind, "error_line": e.line, "error_column": e.column}


def frame(rows: list[dict]):
    """A pandas DataFrame of `rows` with exactly the COLUMNS and their dtypes."""
    import pandas
    if not rows:
        return pandas.DataFrame({c: pandas.Series(dtype=t) for c, t in COLUMNS.items()})
    df = pandas.DataFrame.from_records(rows, columns=list(COLUMNS))
    return df.astype(COLUMNS, copy=False)


def _to_record(self: Identification) -> dict:
    """The result as one flat row (a dict of the columns of sdofid.identify_many), e.g. for
    ``pandas.DataFrame([r.to_record() for r in results])``."""
    return record_of(self)


def _to_records(self: Identification, long: bool = True) -> list[dict]:
    """The rows identify_many gives for this record: the record's row, then (long=True) one
    per channel, per mode (when several) and per hit."""
    return rows_of(self, 0, long)


Identification.to_record = _to_record
Identification.to_records = _to_records
