"""Seeded generator of record files for the batch tests and the throughput bench: free decays,
FRF tables and swept sines with known f_n and zeta, and a few invalid records, written as the
CSV files sdof-id reads. Python standard library and numpy only.

    python3 python/tests/records.py DIR COUNT [SEED]   # writes COUNT files into DIR
"""
import math
import os
import sys

import numpy as np

# Ranges of the generated records: a typical lab's (README "What it identifies").
FN_HZ = (5.0, 200.0)
ZETA = (0.005, 0.08)
SAMPLES_PER_PERIOD = (20.0, 40.0)
NOISE_REL = 0.01           # noise std / peak amplitude: 40 dB, an ordinary accelerometer record
BAD_EVERY = 25             # one record in 25 is invalid (errors must be rows too)


def _decay(rng, path):
    fn, zeta = rng.uniform(*FN_HZ), rng.uniform(*ZETA)
    fs = fn * rng.uniform(*SAMPLES_PER_PERIOD)
    n = int(rng.integers(1500, 4000))
    t = np.arange(n) / fs
    wn = 2 * math.pi * fn
    x = np.exp(-zeta * wn * t) * np.cos(wn * math.sqrt(1 - zeta**2) * t + rng.uniform(0, 6.28))
    x += NOISE_REL * rng.standard_normal(n)
    _write(path, "time_s,accel_ms2", np.column_stack([t, x]))
    return fn, zeta


def _receptance(fn, zeta, f):
    r = f / fn
    return 1.0 / ((2 * math.pi * fn) ** 2 * (1 - r**2 + 2j * zeta * r))


def _frf(rng, path):
    fn, zeta = rng.uniform(*FN_HZ), rng.uniform(*ZETA)
    f = np.linspace(0.2 * fn, 2.5 * fn, int(rng.integers(300, 800)))
    h = _receptance(fn, zeta, f)
    h *= 1 + NOISE_REL * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size))
    _write(path, "frequency_hz,H_re,H_im", np.column_stack([f, h.real, h.imag]))
    return fn, zeta


def _sweep(rng, path):
    fn, zeta = rng.uniform(*FN_HZ), rng.uniform(*ZETA)
    fs = fn * rng.uniform(*SAMPLES_PER_PERIOD)
    n = int(rng.integers(3000, 6000))
    t = np.arange(n) / fs
    f0, f1 = 0.3 * fn, 2.5 * fn  # a linear sweep through the resonance
    u = np.sin(2 * math.pi * (f0 * t + (f1 - f0) * t**2 / (2 * t[-1])))
    m = 2 * n  # response through H(f) with zero padding (no wrap-around)
    freqs = np.fft.rfftfreq(m, 1 / fs)
    y = np.fft.irfft(np.fft.rfft(u, m) * _receptance(fn, zeta, freqs), m)[:n]
    y += NOISE_REL * np.abs(y).max() * rng.standard_normal(n)
    _write(path, "time_s,force_n,disp_m", np.column_stack([t, u, y]))
    return fn, zeta


def _bad(rng, path, i):
    if i % 2:
        with open(path, "w") as f:  # too short to identify
            f.write("time_s,x\n0,1\n0.001,0.5\n0.002,0.2\n")
        return
    t = np.arange(200) / 100.0
    with open(path, "w") as f:  # a text cell in the signal column
        f.write("time_s,x\n")
        for k, v in enumerate(np.cos(7 * t)):
            f.write(f"{t[k]:.6g},{'oops' if k == 57 else format(v, '.9g')}\n")


def _write(path, header, data):
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.9g")


def write_records(directory, count, seed=1, truth=None):
    """Writes `count` records into `directory` (decays, FRFs, sweeps in turn, an invalid one
    every BAD_EVERY) and returns their paths, in order. With a list `truth`, appends to it
    (f_n in Hz, zeta) per record, None for an invalid one."""
    os.makedirs(directory, exist_ok=True)
    rng = np.random.default_rng(seed)
    paths = []
    makers = (_decay, _frf, _sweep)
    for i in range(count):
        path = os.path.join(directory, f"gen_{i:04d}.csv")
        if i % BAD_EVERY == BAD_EVERY - 1:
            _bad(rng, path, i // BAD_EVERY)
            true = None
        else:
            true = makers[i % len(makers)](rng, path)
        paths.append(path)
        if truth is not None:
            truth.append(true)
    return paths


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    write_records(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]) if len(sys.argv) > 3 else 1)
