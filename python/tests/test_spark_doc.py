"""The Spark function of docs/spark.md, run without Spark: its first code block defines SCHEMA
and identify_batches (pandas only); mapInPandas would call identify_batches with an iterator
of pandas DataFrames, which is what this test does.

Environment: PYTHONPATH with the built package, SDOFID_SAMPLES_DIR (sample_records/).
"""
import os
import re
import unittest

import pandas as pd

import sdofid

DOC = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "spark.md")
SAMPLES = os.environ.get(
    "SDOFID_SAMPLES_DIR",
    os.path.join(os.path.dirname(__file__), "..", "..", "sample_records"))


def doc_namespace():
    with open(DOC) as f:
        first = re.search(r"```python\n(.*?)```", f.read(), re.S).group(1)
    ns = {}
    exec(compile(first, DOC, "exec"), ns)
    return ns


class SparkDocTest(unittest.TestCase):
    def test_schema_names_every_column_with_its_type(self):
        ns = doc_namespace()
        fields = [f.split() for f in ns["SCHEMA"].split(", ")]
        self.assertEqual([name for name, _ in fields], list(sdofid.COLUMNS))
        types = {"int64": "bigint", "float64": "double", "object": "string"}
        self.assertEqual([t for _, t in fields], [types[d] for d in sdofid.COLUMNS.values()])

    def test_batches_give_identify_many_rows(self):
        ns = doc_namespace()
        paths = [os.path.join(SAMPLES, n) for n in ("decay_light.csv", "frf_receptance.csv",
                                                     "missing.csv")]
        batches = [pd.DataFrame({"path": paths[:2]}), pd.DataFrame({"path": paths[2:]})]
        out = list(ns["identify_batches"](iter(batches)))
        self.assertEqual(len(out), 2)
        got = pd.concat(out, ignore_index=True)
        want = sdofid.identify_many(paths, threads=1, progress=False)
        cols = [c for c in sdofid.COLUMNS if c != "record"]  # record restarts per batch
        pd.testing.assert_frame_equal(got[cols], want[cols])
        self.assertEqual(got.status.tolist()[-1], "error")


if __name__ == "__main__":
    unittest.main()
