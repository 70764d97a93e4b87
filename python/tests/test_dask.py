"""sdofid.dask: identify_many over the partitions of a dask.bag, a dask.dataframe or a list of
paths, on Dask's local threaded scheduler (python/tests/same_numbers.py runs a LocalCluster of
worker processes).

Environment: PYTHONPATH with the built package, SDOFID_SAMPLES_DIR (sample_records/).
"""
import os
import subprocess
import sys
import unittest

import pandas as pd

import sdofid

SAMPLES = os.environ.get(
    "SDOFID_SAMPLES_DIR",
    os.path.join(os.path.dirname(__file__), "..", "..", "sample_records"))


class DaskTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import dask
        import sdofid.dask  # noqa: F401
        cls.dask = dask
        cls.paths = sdofid.list_records(SAMPLES) + ["/nonexistent/record.csv"]
        cls.want = sdofid.identify_many(cls.paths, threads=1, progress=False)

    def check(self, ddf):
        self.assertEqual(list(ddf.columns), list(sdofid.COLUMNS))
        with self.dask.config.set(scheduler="threads"):
            got = ddf.compute()
        pd.testing.assert_frame_equal(got.reset_index(drop=True), self.want)

    def test_paths_in_small_partitions(self):
        self.check(sdofid.dask.identify(self.paths, partition_size=2))
        self.check(sdofid.dask.identify(self.paths))

    def test_bag_and_dataframe(self):
        import dask.bag
        import dask.dataframe
        self.check(sdofid.dask.identify(dask.bag.from_sequence(self.paths, npartitions=3)))
        ddf = dask.dataframe.from_pandas(pd.DataFrame({"file": self.paths}), npartitions=4)
        self.check(sdofid.dask.identify(ddf, path_column="file"))
        self.check(sdofid.dask.identify(ddf["file"]))

    def test_directory_and_glob(self):
        with self.dask.config.set(scheduler="threads"):
            d = sdofid.dask.identify(SAMPLES).compute()
            g = sdofid.dask.identify(os.path.join(SAMPLES, "*.csv")).compute()
        self.assertEqual(d.source.tolist(), self.paths[:-1])
        self.assertEqual(g.source.tolist(), self.paths[:-1])
        self.assertEqual(len(sdofid.dask.identify([]).compute()), 0)

    def test_options_apply_and_are_checked(self):
        frf = [os.path.join(SAMPLES, "frf_receptance.csv")]
        with self.dask.config.set(scheduler="threads"):
            got = sdofid.dask.identify(frf, band=(40.0, 60.0)).compute()
        self.assertEqual(got.natural_frequency_hz[0],
                         sdofid.identify_file(frf[0], band=(40.0, 60.0)).f_n)
        with self.assertRaises(TypeError):
            sdofid.dask.identify(frf, bandd=(1, 2))

    def test_dask_is_imported_only_by_sdofid_dask(self):
        code = "import sys, sdofid; sdofid.identify_many([]); print('dask' in sys.modules)"
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True)
        self.assertEqual(out.stdout.strip(), "False")


if __name__ == "__main__":
    unittest.main()
