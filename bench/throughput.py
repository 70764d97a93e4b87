#!/usr/bin/python3
"""Batch throughput: records per second on the same 1000 generated records (decays, FRF tables,
swept sines, one invalid in 25; python/tests/records.py, seed 2) for

- the CLI batch, `sdof-id DIR --json -q -j2`;
- sdofid.identify_many(paths, threads=1 and 2) (the GIL released: threads scale);
- sdofid.dask.identify(paths) on a distributed.LocalCluster of 1 and 2 worker processes
  (one thread each), timed warm: after the workers have imported sdofid once;
- the peer: a Python loop of numpy.loadtxt and scipy.optimize.least_squares (a damped cosine
  for decays, a receptance for FRF tables and for the H1 estimate of sweeps), with the
  standard errors from the Jacobian, as one would write it by hand.

Each is timed `--reps` times and the fastest kept (the machine is shared). Needs Debian's
python3-scipy for the peer (`apt-get install python3-scipy`; not a dependency of the build).

    /usr/bin/python3 bench/throughput.py BUILD_DIR [--records 1000] [--reps 2] [--markdown OUT]
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "python", "tests"))
import records  # noqa: E402


def best_of(reps, f):
    """The fastest wall time of `reps` runs of f() (and the last result)."""
    best, out = math.inf, None
    for _ in range(reps):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


# ---- The peer: scipy least_squares ------------------------------------------------------------

def _std(res):
    """Standard errors from the Jacobian at the solution: sqrt(diag((J^T J)^-1) s^2)."""
    j = res.jac
    dof = max(j.shape[0] - j.shape[1], 1)
    s2 = 2 * res.cost / dof
    try:
        return np.sqrt(np.diag(np.linalg.inv(j.T @ j)) * s2)
    except np.linalg.LinAlgError:
        return np.full(j.shape[1], np.nan)


def _peak_hz(x, fs):
    spec = np.abs(np.fft.rfft(x - x.mean(), 8 * x.size))
    return np.argmax(spec[1:]) * fs / (8 * x.size) + fs / (8 * x.size)


def peer_decay(t, x, least_squares):
    fs = (t.size - 1) / (t[-1] - t[0])
    f0 = _peak_hz(x, fs)

    def resid(p):
        fn, zeta, a, phi, c = p
        wn = 2 * np.pi * fn
        wd = wn * np.sqrt(max(1 - zeta**2, 1e-12))
        return a * np.exp(-zeta * wn * t) * np.cos(wd * t + phi) + c - x

    best = None
    for phi in (0.0, np.pi / 2, np.pi, -np.pi / 2):  # the phase is the fit's local trap
        r = least_squares(resid, [f0, 0.02, np.abs(x).max(), phi, 0.0],
                          bounds=([0, 0, -np.inf, -np.inf, -np.inf], [np.inf, 1, np.inf, np.inf, np.inf]))
        if best is None or r.cost < best.cost:
            best = r
    return best.x[0], best.x[1], _std(best)


def peer_frf(f, h, least_squares):
    k = np.argmax(np.abs(h))
    f0 = f[k]
    g0 = h[k] * 2j * 0.02 * f0**2

    def resid(p):
        fn, zeta, gr, gi = p
        m = (gr + 1j * gi) / (fn**2 - f**2 + 2j * zeta * fn * f)
        d = (m - h) / np.abs(h).max()
        return np.concatenate([d.real, d.imag])

    r = least_squares(resid, [f0, 0.02, g0.real, g0.imag], x_scale="jac")
    return r.x[0], r.x[1], _std(r)


def peer_one(path, least_squares):
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[0] < 8 or not np.isfinite(data).all():
        raise ValueError("not a record")
    if data.shape[1] == 2:
        return peer_decay(data[:, 0], data[:, 1], least_squares)
    if data.shape[1] == 3 and "frequency" in open(path).readline():
        return peer_frf(data[:, 0], data[:, 1] + 1j * data[:, 2], least_squares)
    t, u, y = data.T  # a sweep: H1 over the lines the input excites, then the FRF fit
    fs = (t.size - 1) / (t[-1] - t[0])
    uu, yy = np.fft.rfft(u), np.fft.rfft(y)
    f = np.fft.rfftfreq(t.size, 1 / fs)
    keep = np.abs(uu) > 0.1 * np.abs(uu).max()
    return peer_frf(f[keep], yy[keep] / uu[keep], least_squares)


def peer(paths):
    from scipy.optimize import least_squares
    out = []
    for p in paths:
        try:
            out.append(peer_one(p, least_squares)[:2])
        except (ValueError, UnicodeDecodeError, np.linalg.LinAlgError):
            out.append(None)
    return out


# ---- The runs ---------------------------------------------------------------------------------

def median_rel_error(estimates, truth):
    """Median |f_n error| / f_n and |zeta error| / zeta over the valid records (in %)."""
    ef, ez = [], []
    for e, t in zip(estimates, truth):
        if t is None or e is None or not np.isfinite(e[0]):
            continue
        ef.append(abs(e[0] - t[0]) / t[0])
        ez.append(abs(e[1] - t[1]) / t[1])
    return 100 * np.median(ef), 100 * np.median(ez), len(ef)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("build")
    ap.add_argument("--records", type=int, default=1000)
    ap.add_argument("--reps", type=int, default=2)
    ap.add_argument("--markdown")
    a = ap.parse_args()
    sys.path.insert(0, os.path.join(a.build, "python"))
    import sdofid
    import sdofid.dask
    from distributed import Client, LocalCluster

    cli = os.path.join(a.build, "sdof-id")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        truth = []
        paths = records.write_records(tmp, a.records, seed=2, truth=truth)
        n = len(paths)

        def run_cli():
            return subprocess.run([cli, tmp, "--json", "-q", "-j2"], capture_output=True)

        t_cli, _ = best_of(a.reps, run_cli)
        rows.append(("CLI batch `sdof-id DIR --json -j2`", 2, t_cli))
        many = {}
        for threads in (1, 2):
            t, df = best_of(a.reps, lambda: sdofid.identify_many(paths, threads=threads,
                                                                 progress=False))
            many[threads] = df
            rows.append((f"`identify_many(threads={threads})`", threads, t))
        for workers in (1, 2):
            t0 = time.perf_counter()
            with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                              dashboard_address=None) as cluster, Client(cluster):
                start = time.perf_counter() - t0
                sdofid.dask.identify(paths[:4]).compute()  # workers import sdofid
                t, ddf = best_of(a.reps, lambda: sdofid.dask.identify(paths).compute())
            same = ddf.reset_index(drop=True).equals(many[2])
            rows.append((f"`sdofid.dask.identify`, LocalCluster({workers} worker"
                         f"{'s' if workers > 1 else ''}; start {start:.1f} s)"
                         f"{'' if same else ' (DIFFERENT NUMBERS)'}", workers, t))
        t_peer, peer_est = best_of(1, lambda: peer(paths))
        rows.append(("peer: loadtxt + scipy `least_squares` loop", 1, t_peer))
        top = many[2][many[2].part == "record"]
        ours = list(zip(top.natural_frequency_hz, top.damping_ratio))
        acc_ours = median_rel_error(ours, truth)
        acc_peer = median_rel_error(peer_est, truth)

    load = os.getloadavg()
    lines = ["## Batch throughput (Python, Dask)", "",
             f"{n} generated records (python/tests/records.py, seed 2: decays, FRF tables and "
             "swept sines in turn, one invalid in 25), fastest of "
             f"{a.reps} runs (the peer: 1), `bench/throughput.py`. Load average at the end "
             f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} cores (the machine "
             "is shared: absolute figures move with the load, the ratios less).", "",
             "| run | cores used | wall s | records/s | vs CLI batch |", "|---|---|---|---|---|"]
    for name, cores, t in rows:
        lines.append(f"| {name} | {cores} | {t:.2f} | {n / t:.0f} | {t / t_cli:.2f}x |")
    lines += ["", f"Accuracy on the {acc_ours[2]} valid records (median relative error): sdofid "
              f"f_n {acc_ours[0]:.3g} %, zeta {acc_ours[1]:.3g} %; the peer on {acc_peer[2]} "
              f"f_n {acc_peer[0]:.3g} %, zeta {acc_peer[1]:.3g} %.", ""]
    t1 = [t for name, _, t in rows if "threads=1" in name][0]
    t2 = [t for name, _, t in rows if "threads=2" in name][0]
    d1, d2 = [t for name, _, t in rows if "LocalCluster" in name]
    lines += [f"Scaling: identify_many 1 -> 2 threads {t1 / t2:.2f}x; Dask 1 -> 2 workers "
              f"{d1 / d2:.2f}x; Dask (2 workers) / CLI batch (-j2) wall time {d2 / t_cli:.2f}x."]
    text = "\n".join(lines) + "\n"
    print(text)
    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
