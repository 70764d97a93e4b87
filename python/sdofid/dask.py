"""sdofid on a Dask cluster: identify_many mapped over the partitions of a dask.bag or of the
file paths of a dask.dataframe, the result a dask DataFrame with the columns of
identify_many (sdofid.COLUMNS). Dask is imported when identify is called, not before.

Every worker needs the sdofid package importable (PYTHONPATH=<build>/python, or installed by
``cmake --install``), numpy and pandas, and must see the record files at the same paths as the
client (a shared file system): the workers read the files, only paths travel.

    from distributed import Client, LocalCluster
    import sdofid.dask
    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster):
        df = sdofid.dask.identify("records/*.csv").compute()
"""
import glob
import os
from collections.abc import Iterable

from ._batch import check_options, rows_many
from ._frame import frame

__all__ = ["identify", "PARTITION_SIZE", "TASKS"]

#: The most records per task when identify makes the partitions itself (from paths): a task
#: then takes about 0.1-1 s (a record takes 4-40 ms, some seconds: bench/RESULTS.md), long
#: beside Dask's overhead of a few ms a task.
PARTITION_SIZE = 25
#: Fewer records per task when there are fewer than PARTITION_SIZE x TASKS records: at least
#: this many tasks, so that one slow record (a low-SNR decay can take 50x the median) does not
#: leave the other workers idle at the end of the run.
TASKS = 64


def _paths_of(pattern: str | os.PathLike) -> list[str]:
    """A directory: its records (as ``sdof-id DIR``); a glob pattern: its matches, sorted;
    otherwise the one path."""
    from ._api import list_records
    p = os.fspath(pattern)
    if os.path.isdir(p):
        return list_records(p)
    if glob.has_magic(p):
        return sorted(glob.glob(p))
    return [p]


def _partition(items, first: int, threads: int, long: bool, options: dict):
    """Runs on a worker: one partition's items (a list, or a pandas Series of paths) as a
    pandas DataFrame, the records numbered from `first`."""
    items = items.tolist() if hasattr(items, "tolist") else list(items)
    return frame(rows_many(items, threads=threads, progress=False, long=long, options=options,
                           first=first))


def _delayed_partitions(paths_or_bag, path_column: str, partition_size: int | None):
    """The partitions as a list of dask Delayed objects (or plain lists), and their first
    record numbers (ints, or Delayed sums of the lengths before them)."""
    import dask
    import dask.bag
    import dask.dataframe

    if isinstance(paths_or_bag, (str, os.PathLike)):
        paths_or_bag = _paths_of(paths_or_bag)
    if isinstance(paths_or_bag, dask.dataframe.DataFrame):
        paths_or_bag = paths_or_bag[path_column]
    if isinstance(paths_or_bag, (dask.bag.Bag, dask.dataframe.Series)):
        parts = paths_or_bag.to_delayed()
        firsts, first = [], 0
        for p in parts:  # a chain of sums: each partition waits for the lengths before it only
            firsts.append(first)
            first = dask.delayed(_add_len)(first, p)
        return parts, firsts
    if not isinstance(paths_or_bag, Iterable):
        raise TypeError("identify() takes paths (a list, a directory or a glob pattern), a "
                        f"dask.bag or a dask.dataframe, not {type(paths_or_bag).__name__}")
    items = list(paths_or_bag)
    if partition_size is None:
        partition_size = min(PARTITION_SIZE, max(1, -(-len(items) // TASKS)))
    parts = [items[i:i + partition_size] for i in range(0, len(items), partition_size)]
    return parts, list(range(0, len(items), partition_size))


def _add_len(first: int, part) -> int:
    return first + len(part)


def identify(paths_or_bag, *, path_column: str = "path", partition_size: int | None = None,
             threads: int = 1, long: bool = True, **options):
    """Identifies records on a Dask cluster (the current dask scheduler: a distributed Client
    when one is active) and returns a dask DataFrame with the columns of
    sdofid.identify_many, in the order of the records; ``.compute()`` gives the pandas
    DataFrame identify_many would, record numbers included.

    Args:
        paths_or_bag: record paths (a list, a directory, or a glob pattern such as
            ``"records/*.csv"``), a dask.bag of the items identify_many takes, or a
            dask.dataframe (its column `path_column`) or dask Series of paths.
        path_column: the column of paths of a dask.dataframe.
        partition_size: records per task when the partitions are made here (from paths);
            None: ceil(records / TASKS), at most PARTITION_SIZE.
        threads: threads per task (1: one task per worker thread is the parallelism).
        long: also the rows of channels, modes and hits, as identify_many.
        **options: the options of identify_many (band=(low_hz, high_hz), mass_kg, model,
            ...), the same for every record.

    Returns:
        dask.dataframe.DataFrame: lazy; errors are rows (status 'error'), never exceptions.
    """
    import dask
    import dask.dataframe

    check_options(options)
    if partition_size is not None and partition_size < 1:
        raise ValueError("partition_size must be >= 1")
    parts, firsts = _delayed_partitions(paths_or_bag, path_column, partition_size)
    part = dask.delayed(_partition, pure=True)
    frames = [part(p, first, threads, long, options) for p, first in zip(parts, firsts)]
    meta = frame([])
    if not frames:
        return dask.dataframe.from_pandas(meta, npartitions=1)
    return dask.dataframe.from_delayed(frames, meta=meta, verify_meta=False)

