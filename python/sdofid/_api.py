"""The typed, documented functions of sdofid on one record (the compiled module does the work,
with the GIL released)."""
import json
import os
from collections.abc import Sequence

import numpy

from . import _sdofid
from ._sdofid import Identification

__all__ = ["identify_decay", "identify_frf", "identify_sweep", "identify_file", "list_records",
           "FRF_MODELS"]

#: A real array: a numpy array or a sequence of numbers (converted to float64).
RealArray = numpy.ndarray | Sequence[float]
#: A complex array: a numpy array or a sequence of complex numbers.
ComplexArray = numpy.ndarray | Sequence[complex]
#: A frequency band (low_hz, high_hz).
Band = tuple[float, float]
#: A file path.
Path = str | os.PathLike

#: The FRF shapes `model` accepts (THEORY.md section 4).
FRF_MODELS = ("receptance", "mobility", "accelerance", "base-relative", "transmissibility",
              "eccentric-mass", "transmitted-force", "seismometer", "accelerometer")

_OPTIONS = """
    Options shared by every function (keyword only):
        band: (low_hz, high_hz), the frequency band in Hz of the mode to identify
            (band-pass for decays, line range for FRFs); None: chosen from the record.
        mass_kg: the known mass in kg; then ``physical`` holds the stiffness k in N/m and
            the damping c and critical damping c_c in N s/m.
        model: the FRF shape for FRF tables and sweeps, one of sdofid.FRF_MODELS
            (receptance: displacement / force in m/N; mobility: (m/s)/N; accelerance:
            (m/s^2)/N; ...); None: the shape the file's names or header state, else the
            one of least BIC (Identification.model_source says which).
        remove_drift: free decays: model a linear drift besides the offset (None: decided
            from the record).
        max_iterations: iteration limit of every nonlinear fit (>= 1).
        keep_curves: keep the data and the fitted curve in ``Identification.curves``.

    Returns:
        Identification: f_n (Hz), zeta, their standard errors, the method, every
        estimate, the fit quality and the warnings; ``to_dict()`` is the JSON object of
        ``sdof-id --json``, ``to_record()`` one flat row.

    Raises:
        sdofid.MalformedRecordError (a ValueError): the data are not a valid record (a
        non-finite sample, too few samples, time stamps not increasing; the message names
        the index). sdofid.NotIdentifiableError (a ValueError): no identifiable resonance.
        sdofid.InvalidArgumentError (a ValueError): an option out of range.
        ValueError, TypeError: arguments of the wrong shape or type. Every sdofid
        exception is an sdofid.Error with kind, exit_code, message, file, line, column.
"""


def _with_options(f):
    f.__doc__ = f.__doc__.rstrip() + "\n" + _OPTIONS
    return f


@_with_options
def identify_decay(samples: RealArray, *, sample_rate_hz: float | None = None,
                   time_s: RealArray | None = None, name: str = "response", source: str = "",
                   band: Band | None = None, mass_kg: float | None = None,
                   model: str | None = None, remove_drift: bool | None = None,
                   max_iterations: int = 100, keep_curves: bool = False) -> Identification:
    """Identifies a free decay (THEORY.md sections 2-3): the response `samples` (any unit),
    sampled uniformly at `sample_rate_hz` (Hz) or at the time stamps `time_s` (seconds,
    increasing and uniform within a quarter sample); give exactly one of the two. `name` is
    the channel name and `source` the record's name in messages and in the JSON ("file")."""
    return _sdofid.identify_decay(
        samples, sample_rate_hz=sample_rate_hz, time_s=time_s, name=name, source=source,
        band=band, mass_kg=mass_kg, model=model, remove_drift=remove_drift,
        max_iterations=max_iterations, keep_curves=keep_curves)


@_with_options
def identify_frf(frequency_hz: RealArray, response: ComplexArray,
                 coherence: RealArray | None = None, *, magnitude_only: bool = False,
                 name: str = "H", source: str = "", band: Band | None = None,
                 mass_kg: float | None = None, model: str | None = None,
                 remove_drift: bool | None = None, max_iterations: int = 100,
                 keep_curves: bool = False) -> Identification:
    """Identifies an FRF table (THEORY.md sections 4-5): `frequency_hz` (Hz, >= 0, strictly
    increasing), the complex FRF `response` H = re + 1j im in the units of `model` (or |H|
    with magnitude_only=True: half-power and magnitude fits only), and optionally the
    coherence per line (0..1)."""
    return _sdofid.identify_frf(
        frequency_hz, response, coherence, magnitude_only=magnitude_only, name=name,
        source=source, band=band, mass_kg=mass_kg, model=model, remove_drift=remove_drift,
        max_iterations=max_iterations, keep_curves=keep_curves)


@_with_options
def identify_sweep(input: RealArray, output: RealArray, *, sample_rate_hz: float | None = None,
                   time_s: RealArray | None = None, frequency_domain: bool = False,
                   source: str = "", band: Band | None = None, mass_kg: float | None = None,
                   model: str | None = None, remove_drift: bool | None = None,
                   max_iterations: int = 100, keep_curves: bool = False) -> Identification:
    """Identifies a swept-sine record (THEORY.md sections 4, 6): the excitation `input` (e.g.
    force in N) and the response `output` (in the units `model` names), sampled at
    `sample_rate_hz` (Hz) or at `time_s` (s). frequency_domain=False fits the oscillator
    driven by the measured input in the time domain; True estimates the FRF (H1/H2) and fits
    it (``sdof-id --frf``)."""
    return _sdofid.identify_sweep(
        input, output, sample_rate_hz=sample_rate_hz, time_s=time_s,
        frequency_domain=frequency_domain, source=source, band=band, mass_kg=mass_kg,
        model=model, remove_drift=remove_drift, max_iterations=max_iterations,
        keep_curves=keep_curves)


@_with_options
def identify_file(path: Path, *, column: str | int | None = None, input: str | int | None = None,
                  output: str | int | None = None, sample_rate_hz: float | None = None,
                  frf: bool = False, block: int | None = None, band: Band | None = None,
                  mass_kg: float | None = None, model: str | None = None,
                  remove_drift: bool | None = None, max_iterations: int = 100,
                  keep_curves: bool = False) -> Identification:
    """Identifies a record file as ``sdof-id FILE`` does (a CSV time record, a CSV FRF table,
    a UFF dataset 58): `column` is the response column (name or 1-based index), `input` and
    `output` the sweep columns, `sample_rate_hz` (Hz) for records without a time column,
    `frf` the frequency-domain route, `block` the 1-based UFF block.

    A missing file raises sdofid.RecordNotFoundError (a FileNotFoundError), an unreadable one
    sdofid.RecordPermissionError (a PermissionError), a directory
    sdofid.RecordIsADirectoryError (an IsADirectoryError)."""
    return _sdofid.identify_file(
        os.fspath(path), column=_column(column), input=_column(input), output=_column(output),
        sample_rate_hz=sample_rate_hz, frf=frf, block=block, band=band, mass_kg=mass_kg,
        model=model, remove_drift=remove_drift, max_iterations=max_iterations,
        keep_curves=keep_curves)


def list_records(directory: Path) -> list[str]:
    """The records of `directory` that ``sdof-id DIR`` would identify (its record files by
    extension, not recursing, sorted by name). Raises sdofid.RecordNotFoundError when it does
    not exist, sdofid.RecordIOError when it holds no record."""
    return _sdofid.list_records(os.fspath(directory))


def _column(c: str | int | None) -> str | None:
    if c is None or isinstance(c, str):
        return c
    if isinstance(c, int) and not isinstance(c, bool):
        return str(c)
    raise TypeError(f"a column is a name (str) or a 1-based index (int), not {type(c).__name__}")


def _to_dict(self: Identification) -> dict:
    """The JSON object of ``sdof-id --json`` as a dict (numbers that are not finite: None)."""
    return json.loads(_sdofid_to_json(self, -1))


_sdofid_to_json = Identification.to_json
Identification.to_dict = _to_dict
