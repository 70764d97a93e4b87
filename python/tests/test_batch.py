"""identify_many and the GIL: many records on threads, a DataFrame with errors as rows.

Environment: PYTHONPATH with the built package, SDOFID_SAMPLES_DIR (sample_records/).
"""
import math
import os
import tempfile
import threading
import time
import unittest

import numpy as np
import pandas as pd

import sdofid
import records

SAMPLES = os.environ.get(
    "SDOFID_SAMPLES_DIR",
    os.path.join(os.path.dirname(__file__), "..", "..", "sample_records"))


def decay(n, fs=1000.0, fn=17.0, zeta=0.02, seed=3):
    t = np.arange(n) / fs
    wn = 2 * math.pi * fn
    x = np.exp(-zeta * wn * t) * np.cos(wn * math.sqrt(1 - zeta**2) * t)
    return x + 0.005 * np.random.default_rng(seed).standard_normal(n)


class GilTest(unittest.TestCase):
    def test_python_runs_while_a_record_is_identified(self):
        # A long record identified on a thread; meanwhile this thread counts. With the GIL held
        # during the call this thread would stand still for the whole call; released, it never
        # waits longer than a scheduler slice.
        x = decay(2_000_000, fs=50_000.0, fn=170.0, zeta=0.0005)
        calls, done = [], threading.Event()

        def work():
            for _ in range(2):
                t0 = time.perf_counter()
                sdofid.identify_decay(x, sample_rate_hz=50_000.0)
                calls.append(time.perf_counter() - t0)
            done.set()

        th = threading.Thread(target=work)
        last, gap = time.perf_counter(), 0.0
        th.start()
        while not done.is_set():
            now = time.perf_counter()
            gap, last = max(gap, now - last), now
        th.join()
        self.assertLess(gap, 0.5 * min(calls), f"longest stall {gap:.3f} s, calls {calls}")


class IdentifyManyTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.paths = records.write_records(cls.tmp.name, 26)  # 25th (index 24) is invalid
        cls.paths += [os.path.join(SAMPLES, "decay_light.csv"), "/nonexistent/record.csv"]

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_rows_columns_and_errors(self):
        df = sdofid.identify_many(self.paths, threads=2, progress=False)
        self.assertIsInstance(df, pd.DataFrame)
        self.assertEqual(list(df.columns), list(sdofid.COLUMNS))
        self.assertEqual({c: str(t) for c, t in df.dtypes.items()}, sdofid.COLUMNS)
        top = df[df.part == "record"]
        self.assertEqual(top.record.tolist(), list(range(len(self.paths))))
        self.assertEqual(top.source.tolist(), self.paths)
        bad = top[top.status == "error"]
        self.assertEqual(bad.record.tolist(), [24, 27])
        self.assertEqual(bad.exit_code.tolist(), [4, 3])  # malformed, unreadable
        self.assertEqual(bad.error_kind.tolist(), ["malformed_input", "io"])
        self.assertTrue(bad.natural_frequency_hz.isna().all())
        self.assertTrue((bad.error != "").all())
        good = top[top.status != "error"]
        self.assertTrue(set(good.kind) <= {"free_decay", "frf", "sweep", "impact", "ambient"})
        self.assertTrue(good.natural_frequency_hz.between(1, 1000).all())
        self.assertTrue(((good.exit_code == 0) | (good.exit_code == 6)).all())
        # Each row is the record's own result.
        r = sdofid.identify_file(self.paths[0])
        row = top.iloc[0]
        self.assertEqual(row.natural_frequency_hz, r.f_n)
        self.assertEqual(row.damping_ratio_std, r.zeta_std)
        self.assertEqual(row.warnings, sdofid.WARNING_SEPARATOR.join(r.warnings))
        same = pd.Series(r.to_record()).compare(row.astype(object))
        self.assertTrue(same.empty, same)

    def test_threads_give_the_sequential_frame(self):
        one = sdofid.identify_many(self.paths, threads=1, progress=False)
        two = sdofid.identify_many(self.paths, threads=3, progress=False)
        pd.testing.assert_frame_equal(one, two)

    def test_records_in_memory_and_options(self):
        x = decay(3000)
        t = np.arange(3000) / 1000.0
        tt, u, y = np.loadtxt(os.path.join(SAMPLES, "sweep_force_acc.csv"), delimiter=",",
                              skiprows=1, unpack=True)
        items = [(1000.0, x), (t, x), (tt, np.vstack([u, y])), {"samples": x, "sample_rate_hz": 1e3},
                 (1000.0, np.ones((3, 3))), (1000.0, x[:4])]
        df = sdofid.identify_many(items, threads=2, progress=False, model="accelerance",
                                  band=(10.0, 30.0))
        ref = sdofid.identify_decay(x, sample_rate_hz=1000.0, band=(10.0, 30.0))
        self.assertEqual(df.natural_frequency_hz[0], ref.f_n)
        self.assertEqual(df.natural_frequency_hz[1], ref.f_n)  # time stamps of the same grid
        self.assertEqual(df.natural_frequency_hz[3], ref.f_n)
        self.assertEqual(df.kind[2], "sweep")
        self.assertEqual(df.model[2], "accelerance")
        self.assertEqual(df.source.tolist()[:2], ["items[0]", "items[1]"])
        self.assertEqual(df.status[4], "error")
        self.assertEqual(df.error_kind[4], "invalid_argument")
        self.assertIn("shape", df.error[4])
        self.assertEqual(df.status[5], "error")
        self.assertEqual(df.exit_code[5], 4)
        with self.assertRaises(TypeError):
            sdofid.identify_many(items, colum="x")  # a misspelt option is the caller's error

    def test_empty_and_progress_bar(self):
        empty = sdofid.identify_many([], progress=False)
        self.assertEqual(len(empty), 0)
        self.assertEqual({c: str(t) for c, t in empty.dtypes.items()}, sdofid.COLUMNS)
        import contextlib
        import io
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            sdofid.identify_many(self.paths[:3], threads=1, progress=True)
        self.assertIn("3/3", err.getvalue())

    def test_long_form_rows_follow_the_parts(self):
        r = sdofid.identify_file(os.path.join(SAMPLES, "decay_two_channel.csv"), column=3)
        rows = r.to_records()
        self.assertEqual(rows[0]["part"], "record")
        parts = [row["part"] for row in rows[1:]]
        self.assertEqual(parts, ["channel"] * len(r.channels)
                         + (["mode"] * len(r.modes) if len(r.modes) > 1 else [])
                         + ["hit"] * len(r.hits))
        for row, c in zip(rows[1:], r.channels):
            self.assertEqual(row["channel"], c.channel)
            self.assertEqual(row["natural_frequency_hz"], c.estimate.natural_frequency_hz)
        self.assertEqual(r.to_records(long=False), rows[:1])


if __name__ == "__main__":
    unittest.main()
