"""Same numbers everywhere: 200 records (the shared cases, the sample records and generated
ones) through the CLI batch (`sdof-id --json -j2`), sdofid.identify_many(threads=2) and
sdofid.dask.identify on a distributed.LocalCluster of 2 worker processes; every number,
status, warning and error must agree exactly.

    SDOFID_CLI=build/sdof-id SDOFID_SHARED_DIR=../shared SDOFID_SAMPLES_DIR=sample_records \
        PYTHONPATH=build/python:python/tests /usr/bin/python3 python/tests/same_numbers.py
"""
import glob
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import pandas as pd

import records
import sdofid
import sdofid.dask

RECORDS = 200
NUMBERS = ("natural_frequency_hz", "natural_frequency_hz_std", "damping_ratio",
           "damping_ratio_std")


def the_records(directory):
    shared = sorted(glob.glob(os.path.join(os.environ["SDOFID_SHARED_DIR"], "cases", "*.csv")))
    samples = sorted(glob.glob(os.path.join(os.environ["SDOFID_SAMPLES_DIR"], "*.csv")))
    given = shared + samples
    return given + records.write_records(directory, RECORDS - len(given))


def same_number(json_value, value):
    """JSON null is a number that is not finite (nan: none; inf: unbounded)."""
    if json_value is None:
        return not math.isfinite(value)
    return json_value == value  # exactly: both are the library's double


def check_numbers(where, obj, row, problems):
    for k in NUMBERS:
        if k in obj and not same_number(obj[k], row[k]):
            problems.append(f"{where}: {k} {obj[k]!r} (CLI) != {row[k]!r}")


def check_record(obj, rows, problems):
    """One CLI JSON object against the rows of its record."""
    top = rows[0]
    where = top["source"]
    if "error" in obj:
        want = {"status": "error", "source": obj.get("file", ""), "error": obj["error"],
                "exit_code": obj["exit_code"],
                "error_line": obj.get("line", 0), "error_column": obj.get("column", 0)}
        for k, v in want.items():
            if top[k] != v:
                problems.append(f"{where}: {k} {v!r} (CLI) != {top[k]!r}")
        return
    want = {"status": obj.get("status", "ok"), "kind": obj["kind"], "method": obj["method"],
            "model": obj.get("model", ""), "channel": obj.get("channel", ""),
            "warnings": sdofid.WARNING_SEPARATOR.join(obj["warnings"]),
            "damping_model": obj.get("damping_model", "viscous")}
    for k, v in want.items():
        if top[k] != v:
            problems.append(f"{where}: {k} {v!r} (CLI) != {top[k]!r}")
    check_numbers(where, obj, top, problems)
    if not same_number(obj["fit"]["r_squared"], top["r_squared"]):
        problems.append(f"{where}: r_squared {obj['fit']['r_squared']!r} != {top['r_squared']!r}")
    parts = [("channel", obj.get("channels", [])),
             ("mode", obj.get("modes", []) if len(obj.get("modes", [])) > 1 else []),
             ("hit", obj.get("hits", []))]
    for part, objs in parts:
        got = [r for r in rows if r["part"] == part]
        if len(got) != len(objs):
            problems.append(f"{where}: {len(objs)} {part}s (CLI) != {len(got)} rows")
            continue
        for i, (o, r) in enumerate(zip(objs, got)):
            check_numbers(f"{where} {part} {i}", o, r, problems)
            if part == "channel" and o.get("channel", r["channel"]) != r["channel"]:
                problems.append(f"{where}: channel {i} {o['channel']!r} != {r['channel']!r}")
            if part == "hit" and "start_s" in o and not same_number(o["start_s"], r["start_s"]):
                problems.append(f"{where}: hit {i} start_s {o['start_s']!r} != {r['start_s']!r}")


def compare(cli_objs, df, name):
    problems = []
    by_record = {k: g.to_dict("records") for k, g in df.groupby("record", sort=True)}
    if sorted(by_record) != list(range(len(cli_objs))):
        return [f"{name}: records {sorted(by_record)[:5]}... != 0..{len(cli_objs) - 1}"]
    for i, obj in enumerate(cli_objs):
        check_record(obj, by_record[i], problems)
    return [f"{name}: {p}" for p in problems]


def timed(label, f):
    t0 = time.perf_counter()
    out = f()
    print(f"{label}: {time.perf_counter() - t0:.1f} s", flush=True)
    return out


def main():
    from distributed import Client, LocalCluster
    with tempfile.TemporaryDirectory() as tmp:
        paths = the_records(tmp)
        assert len(paths) == RECORDS, len(paths)
        cli = timed("CLI batch -j2", lambda: subprocess.run(
            [os.environ["SDOFID_CLI"], "--json", "-q", "-j2", *paths], capture_output=True,
            text=True, timeout=600))
        cli_objs = [json.loads(line) for line in cli.stdout.splitlines()]
        assert len(cli_objs) == RECORDS, (len(cli_objs), cli.stderr[-2000:])
        many = timed("identify_many(threads=2)",
                     lambda: sdofid.identify_many(paths, threads=2, progress=False))
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address=":0") as cluster, Client(cluster):
            on_dask = timed("sdofid.dask.identify, LocalCluster(2 processes)",
                            lambda: sdofid.dask.identify(paths).compute())
    problems = compare(cli_objs, many, "identify_many") + compare(cli_objs, on_dask, "dask")
    try:
        pd.testing.assert_frame_equal(many.reset_index(drop=True),
                                      on_dask.reset_index(drop=True))
    except AssertionError as e:
        problems.append(f"identify_many and dask frames differ: {e}")
    errors = int((many[many.part == "record"].status == "error").sum())
    print(f"{RECORDS} records ({errors} refused), {len(many)} rows: "
          f"{len(problems)} disagreements")
    for p in problems[:50]:
        print(p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
