"""Python that reads like Python: typed signatures in help(), docstrings with units, built-in
exception classes for missing, unreadable and invalid input, results as dicts and rows.

Environment: PYTHONPATH with the built package, SDOFID_SAMPLES_DIR (sample_records/).
"""
import inspect
import os
import pickle
import pydoc
import tempfile
import unittest

import numpy as np
import pandas as pd

import sdofid

SAMPLES = os.environ.get(
    "SDOFID_SAMPLES_DIR",
    os.path.join(os.path.dirname(__file__), "..", "..", "sample_records"))
PUBLIC = (sdofid.identify_decay, sdofid.identify_frf, sdofid.identify_sweep, sdofid.identify_file,
          sdofid.identify_many, sdofid.list_records)


class SignatureTest(unittest.TestCase):
    def test_every_parameter_is_typed(self):
        for f in PUBLIC:
            for p in inspect.signature(f).parameters.values():
                if p.kind is p.VAR_KEYWORD:
                    continue
                self.assertIsNot(p.annotation, p.empty, f"{f.__name__}({p.name}) untyped")

    def test_help_shows_the_band_type_and_units(self):
        text = pydoc.render_doc(sdofid.identify_file, renderer=pydoc.plaintext)
        self.assertIn("band: tuple[float, float] | None = None", text)
        self.assertIn("mass_kg: float | None = None", text)
        self.assertIn("-> sdofid.Identification", text)
        for f in PUBLIC[:4]:
            self.assertIn("Hz", f.__doc__, f.__name__)
        self.assertIn("N/m", sdofid.identify_decay.__doc__)
        self.assertIn("in Hz", sdofid.Identification.natural_frequency_hz.__doc__)


class ExceptionTest(unittest.TestCase):
    def test_missing_file_is_file_not_found(self):
        with self.assertRaises(FileNotFoundError) as cm:
            sdofid.identify_file("/nonexistent/record.csv")
        e = cm.exception
        self.assertIsInstance(e, sdofid.Error)
        self.assertIsInstance(e, sdofid.RecordNotFoundError)
        self.assertEqual((e.kind, e.code, e.exit_code), ("io", "io", 3))
        self.assertEqual(e.filename, "/nonexistent/record.csv")
        self.assertEqual(e.file, "/nonexistent/record.csv")
        self.assertIn("/nonexistent/record.csv", str(e))

    def test_directory_and_permission(self):
        with tempfile.TemporaryDirectory() as tmp:
            with self.assertRaises(IsADirectoryError) as cm:
                sdofid.identify_file(tmp)
            self.assertEqual(cm.exception.kind, "io")
            path = os.path.join(tmp, "locked.csv")
            with open(path, "w") as f:
                f.write("time_s,x\n0,1\n")
            os.chmod(path, 0)
            if os.access(path, os.R_OK):
                self.skipTest("running as a user who reads any file (root)")
            with self.assertRaises(PermissionError) as cm:
                sdofid.identify_file(path)
            self.assertEqual(cm.exception.exit_code, 3)

    def test_invalid_input_is_value_error_with_the_library_kind(self):
        x = np.cos(np.arange(100) * 0.3)
        x[17] = np.nan
        with self.assertRaises(ValueError) as cm:
            sdofid.identify_decay(x, sample_rate_hz=100.0)
        e = cm.exception
        self.assertIsInstance(e, sdofid.MalformedRecordError)
        self.assertEqual((e.kind, e.exit_code), ("malformed_input", 4))
        self.assertIn("samples[17]", str(e))
        with self.assertRaises(ValueError) as cm:
            sdofid.identify_decay(np.ones(4000), sample_rate_hz=100.0)
        self.assertEqual(cm.exception.kind, "not_identifiable")
        self.assertIsInstance(cm.exception, sdofid.NotIdentifiableError)
        with self.assertRaises(ValueError) as cm:
            sdofid.identify_decay(np.cos(np.arange(100.0)), sample_rate_hz=-1.0)
        self.assertEqual(cm.exception.kind, "invalid_argument")
        with self.assertRaises(TypeError):
            sdofid.identify_decay(np.ones(100), sample_rate_hz=1.0, band=(1.0,))
        with self.assertRaises(TypeError):
            sdofid.identify_file(os.path.join(SAMPLES, "decay_light.csv"), column=1.5)

    def test_errors_pickle_with_their_attributes(self):
        try:
            sdofid.identify_file("/nonexistent/record.csv")
        except sdofid.Error as e:
            e2 = pickle.loads(pickle.dumps(e))
            self.assertIs(type(e2), type(e))
            self.assertEqual((e2.kind, e2.exit_code, e2.file, str(e2)),
                             (e.kind, e.exit_code, e.file, str(e)))


class ResultTest(unittest.TestCase):
    def test_dict_and_record(self):
        path = os.path.join(SAMPLES, "frf_receptance.csv")
        r = sdofid.identify_file(path)
        d = r.to_dict()
        self.assertEqual(d["natural_frequency_hz"], r.f_n)
        self.assertEqual(d["file"], path)
        rec = r.to_record()
        self.assertEqual(list(rec), list(sdofid.COLUMNS))
        self.assertEqual(rec["natural_frequency_hz"], r.f_n)
        self.assertEqual(rec["status"], r.status.name)
        self.assertEqual(rec["kind"], "frf")
        self.assertEqual(rec["model"], "receptance")
        df = pd.DataFrame([r.to_record(), sdofid.identify_file(path, band=(40.0, 60.0)).to_record()])
        self.assertEqual(len(df), 2)
        self.assertEqual(r.status, sdofid.Status.ok)
        self.assertEqual(type(r).__module__, "sdofid")


if __name__ == "__main__":
    unittest.main()
