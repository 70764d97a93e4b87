"""The C API of libsdofid.so through ctypes (as MATLAB loadlibrary or LabVIEW would call it):
the struct layouts of sdofid.h, return codes and the thread-local message.

Environment: SDOFID_SHARED_LIB (the path of libsdofid.so); skipped without it.
"""
import ctypes
import json
import math
import os
import unittest

import numpy as np

LIB = os.environ.get("SDOFID_SHARED_LIB")


class Options(ctypes.Structure):  # sdofid_options
    _fields_ = [(n, ctypes.c_double) for n in ("band_low_hz", "band_high_hz", "mass_kg",
                                                "sample_rate_hz")] + \
               [(n, ctypes.c_int32) for n in ("model", "drift", "max_iterations",
                                               "frequency_domain", "uff_block", "reserved")]


RESULT_FIELDS = (
    "natural_frequency_hz natural_frequency_hz_std damping_ratio damping_ratio_std "
    "damped_frequency_hz converged valid r_squared nrmse residual_rms iterations window_start_s "
    "window_end_s band_low_hz band_high_hz sample_rate_hz samples samples_used stiffness_n_per_m "
    "damping_n_s_per_m critical_damping_n_s_per_m kind method estimates warnings status "
    "stiffness_n_per_m_std damping_n_s_per_m_std").split()


class Result(ctypes.Structure):  # sdofid_result: 28 doubles
    _fields_ = [(n, ctypes.c_double) for n in RESULT_FIELDS]


@unittest.skipUnless(LIB, "SDOFID_SHARED_LIB is not set")
class CtypesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        lib = ctypes.CDLL(LIB)
        dp = ctypes.POINTER(ctypes.c_double)
        lib.sdofid_identify_decay.argtypes = [dp, ctypes.c_size_t, ctypes.c_double,
                                              ctypes.POINTER(Options), ctypes.POINTER(Result)]
        lib.sdofid_identify_decay.restype = ctypes.c_int
        lib.sdofid_last_error.restype = ctypes.c_char_p
        lib.sdofid_last_json.restype = ctypes.c_char_p
        lib.sdofid_version.restype = ctypes.c_char_p
        lib.sdofid_method_name.restype = ctypes.c_char_p
        lib.sdofid_copy_last_error.argtypes = [ctypes.c_char_p, ctypes.c_size_t]
        lib.sdofid_copy_last_error.restype = ctypes.c_size_t
        cls.lib = lib

    def decay(self, x, fs, opts=None):
        x = np.ascontiguousarray(x, dtype=np.float64)
        r = Result()
        rc = self.lib.sdofid_identify_decay(
            x.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), x.size, fs,
            ctypes.byref(opts) if opts is not None else None, ctypes.byref(r))
        return rc, r

    def test_decay(self):
        self.assertEqual(self.lib.sdofid_abi_version(), 3)
        self.assertTrue(self.lib.sdofid_version().decode())
        fs, fn, zeta = 500.0, 9.0, 0.03
        t = np.arange(1500) / fs
        wn = 2 * math.pi * fn
        x = np.exp(-zeta * wn * t) * np.cos(wn * math.sqrt(1 - zeta**2) * t)
        x += np.random.default_rng(5).normal(0.0, 0.01, t.size)
        opts = Options()
        opts.mass_kg = 2.0
        rc, r = self.decay(x, fs, opts)
        self.assertEqual(rc, 0, self.lib.sdofid_last_error())
        self.assertAlmostEqual(r.natural_frequency_hz, fn, delta=0.01)
        self.assertAlmostEqual(r.damping_ratio, zeta, delta=0.001)
        self.assertEqual(r.kind, 1.0)  # SDOFID_KIND_FREE_DECAY
        self.assertEqual(r.status, 0.0)  # SDOFID_STATUS_OK
        self.assertEqual(self.lib.sdofid_method_name(int(r.method)).decode(), "time_fit")
        self.assertEqual(r.samples, x.size)
        k = 2.0 * (2 * math.pi * r.natural_frequency_hz) ** 2
        self.assertAlmostEqual(r.stiffness_n_per_m, k, delta=1e-9 * k)
        s_k = 2.0 * r.stiffness_n_per_m * r.natural_frequency_hz_std / r.natural_frequency_hz
        self.assertAlmostEqual(r.stiffness_n_per_m_std, s_k, delta=1e-9 * s_k)
        self.assertTrue(r.damping_n_s_per_m_std > 0)
        j = json.loads(self.lib.sdofid_last_json())
        self.assertEqual(j["natural_frequency_hz"], r.natural_frequency_hz)
        self.assertEqual(j["damping_ratio_std"], r.damping_ratio_std)
        self.assertEqual(j["stiffness_n_per_m_std"], r.stiffness_n_per_m_std)
        self.assertEqual(j["damping_n_s_per_m_std"], r.damping_n_s_per_m_std)
        self.assertEqual(len(j["estimates"]), r.estimates)
        self.assertEqual(self.lib.sdofid_last_error(), b"")

    def test_errors(self):
        x = np.ones(5)
        rc, r = self.decay(x, 100.0)
        self.assertEqual(rc, 4)  # SDOFID_ERROR_MALFORMED_INPUT
        self.assertIn(b"too few", self.lib.sdofid_last_error())
        self.assertTrue(math.isnan(r.natural_frequency_hz))
        buf = ctypes.create_string_buffer(8)
        n = self.lib.sdofid_copy_last_error(buf, len(buf))
        self.assertEqual(n, len(self.lib.sdofid_last_error()))
        self.assertEqual(buf.value, self.lib.sdofid_last_error()[:7])
        opts = Options()
        opts.model = 42
        rc, _ = self.decay(np.ones(100), 100.0, opts)
        self.assertEqual(rc, 2)  # SDOFID_ERROR_INVALID_ARGUMENT


if __name__ == "__main__":
    unittest.main()
