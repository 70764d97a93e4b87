"""identify_many: many records on a pool of threads (the compiled module releases the GIL, so
the threads identify in parallel), the result a pandas DataFrame, errors rows."""
import os
import sys
import time
from collections.abc import Iterable, Mapping
from concurrent.futures import ThreadPoolExecutor

import numpy

from . import _api
from ._errors import Error
from ._frame import error_row, frame, rows_of

__all__ = ["identify_many"]

# Options of identify_file that apply to records in memory too, and those for files only.
_COMMON = ("band", "mass_kg", "model", "remove_drift", "max_iterations")
_FILE_ONLY = ("column", "input", "output", "sample_rate_hz", "frf", "block")


def _identify_arrays(item, source: str, options: dict):
    """A record in memory: (time, signals) or a dict of arguments (see identify_many)."""
    common = {k: v for k, v in options.items() if k in _COMMON}
    if isinstance(item, Mapping):
        kw = {"source": source, **common, **item}
        if "frequency_hz" in kw:
            return _api.identify_frf(kw.pop("frequency_hz"), kw.pop("response"), **kw)
        if "input" in kw:
            return _api.identify_sweep(kw.pop("input"), kw.pop("output"), **kw)
        return _api.identify_decay(kw.pop("samples"), **kw)
    time_or_rate, signals = item
    sig = numpy.asarray(signals, dtype=float)
    when = ({"sample_rate_hz": float(time_or_rate)} if numpy.ndim(time_or_rate) == 0
            else {"time_s": time_or_rate})
    if sig.ndim == 1:
        return _api.identify_decay(sig, source=source, **when, **common)
    if sig.ndim == 2 and 2 in sig.shape:
        u, y = sig if sig.shape[0] == 2 else sig.T
        return _api.identify_sweep(u, y, source=source, frequency_domain=options.get("frf", False),
                                   **when, **common)
    raise ValueError(f"{source}: signals must be one response (1-D) or an input and an output "
                     f"(2 x N or N x 2), not an array of shape {sig.shape}")


def _one(index: int, item, options: dict, long: bool) -> list[dict]:
    is_path = isinstance(item, (str, os.PathLike))
    source = os.fspath(item) if is_path else f"items[{index}]"
    try:
        if is_path:
            r = _api.identify_file(item, **options)
        else:
            r = _identify_arrays(item, source, options)
    except Error as e:
        return [error_row(e, index, source)]
    except (TypeError, ValueError) as e:  # an item of the wrong shape or type: its own row
        return [error_row(_item_error(e, source), index, source)]
    return rows_of(r, index, long)


def _item_error(e: Exception, source: str) -> Error:
    from ._errors import library_error
    usage = 2  # ExitCode::kUsage: what sdof-id exits with on a bad argument
    return library_error("invalid_argument", usage, str(e), "", 0, 0, f"{source}: {e}")


class _Bar:
    """A progress line on stderr: tqdm when installed, else a plain bar redrawn at most every
    REDRAW_S seconds."""

    REDRAW_S = 0.1  # a convention: ten redraws a second read as smooth and cost nothing

    def __init__(self, total: int, enabled: bool):
        self.total, self.done, self.failed = total, 0, 0
        self.enabled, self.tqdm, self.last = enabled and total > 0, None, 0.0
        self.start = time.monotonic()
        if self.enabled:
            try:
                from tqdm import tqdm
                self.tqdm = tqdm(total=total, unit="record", file=sys.stderr)
            except ImportError:
                pass

    def update(self, failed: bool) -> None:
        self.done += 1
        self.failed += failed
        if not self.enabled:
            return
        if self.tqdm is not None:
            self.tqdm.update(1)
            if failed:
                self.tqdm.set_postfix(failed=self.failed, refresh=False)
            return
        now = time.monotonic()
        if now - self.last >= self.REDRAW_S or self.done == self.total:
            self.last = now
            width = 30
            fill = width * self.done // self.total
            rate = self.done / max(now - self.start, 1e-9)
            sys.stderr.write(f"\r[{'#' * fill}{'.' * (width - fill)}] {self.done}/{self.total} "
                             f"records, {self.failed} failed, {rate:.1f} records/s")
            sys.stderr.flush()

    def close(self) -> None:
        if self.tqdm is not None:
            self.tqdm.close()
        elif self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()


def identify_many(items: Iterable, *, threads: int | None = None, progress: bool | None = None,
                  long: bool = True, **options):
    """Identifies many records and returns a pandas DataFrame, one row per record (and, with
    long=True, one more per channel, per mode and per hit of a record that has several), with
    the columns of sdofid.COLUMNS: record (position in `items`), source, part ('record',
    'channel', 'mode', 'hit'), part_index, channel, status ('ok', 'suspect', 'error'), kind,
    natural_frequency_hz and its _std (Hz), damping_ratio and its _std, method, model,
    damping_model, start_s (s, hits), r_squared, warnings (joined by '; '), exit_code (as
    sdof-id: 0 ok, 6 suspect, 2-5 refused), error, error_kind, error_line, error_column.
    A record that fails is a row with status 'error', never an exception.

    Args:
        items: record files (str or os.PathLike, read as ``sdof-id FILE``), and records in
            memory: a tuple (time_s array or sample rate in Hz, signals) where signals is a
            response (1-D: a free decay) or an input and an output (2 x N or N x 2: a sweep),
            or a dict of the arguments of identify_frf (with 'frequency_hz'), identify_sweep
            (with 'input') or identify_decay (with 'samples').
        threads: records identified at once (None: one per core, os.cpu_count()).
        progress: a progress bar on stderr (tqdm if installed); None: when stderr is a
            terminal.
        long: also the rows of channels, modes and hits.
        **options: the keyword options of identify_file (band=(low_hz, high_hz), mass_kg,
            model, remove_drift, max_iterations, column, input, output, sample_rate_hz, frf,
            block); the records in memory take band, mass_kg, model, remove_drift,
            max_iterations (and frf, as frequency_domain, for sweeps).

    Returns:
        pandas.DataFrame: the rows in the order of `items`.
    """
    return frame(rows_many(items, threads=threads, progress=progress, long=long,
                           options=options))


def check_options(options: dict) -> None:
    """TypeError for an option identify_many does not take."""
    unknown = set(options) - set(_COMMON) - set(_FILE_ONLY)
    if unknown:
        raise TypeError(f"identify_many() got unknown options: {', '.join(sorted(unknown))}")


def rows_many(items: Iterable, *, threads: int | None, progress: bool | None, long: bool,
              options: dict, first: int = 0) -> list[dict]:
    """The rows of identify_many, the records numbered from `first` (a Dask partition's)."""
    check_options(options)
    items = list(items)
    threads = (os.cpu_count() or 1) if threads is None else int(threads)
    if threads < 1:
        raise ValueError("threads must be >= 1")
    if progress is None:
        progress = sys.stderr is not None and sys.stderr.isatty()
    bar = _Bar(len(items), progress)
    results: list[list[dict]] = [[] for _ in items]
    try:
        if threads == 1 or len(items) <= 1:
            for i, item in enumerate(items):
                results[i] = _one(first + i, item, options, long)
                bar.update(results[i][0]["status"] == "error")
        else:
            with ThreadPoolExecutor(max_workers=min(threads, len(items))) as pool:
                futures = [pool.submit(_one, first + i, item, options, long)
                           for i, item in enumerate(items)]
                for i, f in enumerate(futures):  # in order: the bar advances as they finish
                    results[i] = f.result()
                    bar.update(results[i][0]["status"] == "error")
    finally:
        bar.close()
    return [row for rows in results for row in rows]
