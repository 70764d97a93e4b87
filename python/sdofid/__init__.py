"""sdofid: identify the natural frequency f_n (Hz) and damping ratio zeta of a single-degree-
of-freedom oscillator, with standard errors, from a free decay, an FRF or a swept-sine record.

One record: identify_decay, identify_frf, identify_sweep (numpy arrays) and identify_file (a
CSV, FRF table or UFF file, as ``sdof-id FILE``) return an Identification. Many records:
identify_many(items, threads=N) returns a pandas DataFrame (the columns: sdofid.COLUMNS), and
sdofid.dask.identify does the same on a Dask cluster (``import sdofid.dask``; needs dask).

Errors raise subclasses of sdofid.Error that are also FileNotFoundError, PermissionError,
IsADirectoryError (files) or ValueError (invalid records and options), with the library's
error ``kind`` and ``exit_code`` as attributes. The GIL is released while a record is
identified, so Python threads identify in parallel.
"""
from ._sdofid import (BackbonePoint, ChannelResult, ChannelRole, DampingModel, Estimate,
                      FitQuality, HitResult, Identification, ModeEstimate, Status, __version__)
from ._errors import (Error, InternalError, InvalidArgumentError, MalformedRecordError,
                      NotIdentifiableError, RecordIOError, RecordIsADirectoryError,
                      RecordNotFoundError, RecordPermissionError)
from ._api import (FRF_MODELS, identify_decay, identify_file, identify_frf, identify_sweep,
                   list_records)
from ._frame import COLUMNS, WARNING_SEPARATOR
from ._batch import identify_many

for _cls in (BackbonePoint, ChannelResult, ChannelRole, DampingModel, Estimate, FitQuality,
             HitResult, Identification, ModeEstimate, Status, Error, InternalError,
             InvalidArgumentError, MalformedRecordError, NotIdentifiableError, RecordIOError,
             RecordIsADirectoryError, RecordNotFoundError, RecordPermissionError):
    _cls.__module__ = __name__  # help() and repr name sdofid.X, not the private modules
for _f in (identify_decay, identify_file, identify_frf, identify_sweep, list_records,
           identify_many):
    _f.__module__ = __name__
del _cls, _f

__all__ = [
    "identify_decay", "identify_frf", "identify_sweep", "identify_file", "identify_many",
    "list_records",
    "Identification", "Estimate", "FitQuality", "ModeEstimate", "ChannelResult", "HitResult",
    "BackbonePoint", "Status", "ChannelRole", "DampingModel", "COLUMNS", "WARNING_SEPARATOR",
    "FRF_MODELS", "Error", "RecordNotFoundError", "RecordPermissionError",
    "RecordIsADirectoryError", "RecordIOError", "InvalidArgumentError", "MalformedRecordError",
    "NotIdentifiableError", "InternalError", "__version__",
]
