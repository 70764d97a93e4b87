#!/usr/bin/python3
"""Batch throughput: records per second on the same 1000 generated records (decays, FRF tables,
swept sines, one invalid in 25; python/tests/records.py, seed 2) for

- the CLI batch, `sdof-id FILES --json -q -j2`;
- sdofid.identify_many(paths, threads=1 and 2) (the GIL released: threads scale);
- sdofid.dask.identify(paths) on a distributed.LocalCluster of 1 and 2 worker processes
  (one thread each), timed warm: after the workers have imported sdofid once;
- the peer: a Python loop of numpy.loadtxt and scipy.optimize.least_squares (a damped cosine
  for decays, a receptance for FRF tables and for the H1 estimate of sweeps), with the
  standard errors from the Jacobian, as one would write it by hand.

Each is timed `--reps` times, interleaved, and the fastest kept (the machine is shared), with
the CPU time of the process tree beside the wall time. Needs Debian's
python3-scipy for the peer (`apt-get install python3-scipy`; not a dependency of the build).

    /usr/bin/python3 bench/throughput.py BUILD_DIR [--records 1000] [--reps 2] [--markdown OUT]
"""
import argparse
import importlib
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


def cpu_s():
    """CPU seconds of this process, its live children (the Dask workers) and its reaped ones
    (the CLI): the work done, whatever share of the machine the run got."""
    import resource

    import psutil  # a dependency of distributed
    me = psutil.Process()
    live = 0.0
    for c in me.children(recursive=True):
        try:
            t = c.cpu_times()
            live += t.user + t.system
        except psutil.Error:
            pass
    dead = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + live + dead.ru_utime + dead.ru_stime


def measure(f):
    c0, t0 = cpu_s(), time.perf_counter()
    out = f()
    return time.perf_counter() - t0, cpu_s() - c0, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("build")
    ap.add_argument("--records", type=int, default=1000)
    ap.add_argument("--reps", type=int, default=2)
    ap.add_argument("--peer-every", type=int, default=4,
                    help="the peer runs on every Nth record (it is the slowest)")
    ap.add_argument("--markdown")
    a = ap.parse_args()
    sys.path.insert(0, os.path.join(a.build, "python"))
    import sdofid
    import sdofid.dask
    from distributed import Client, LocalCluster

    cli = os.path.join(a.build, "sdof-id")
    with tempfile.TemporaryDirectory() as tmp:
        truth = []
        paths = records.write_records(tmp, a.records, seed=2, truth=truth)
        n = len(paths)

        def run_cli():
            out = subprocess.run([cli, "--json", "-q", "-j2", *paths], capture_output=True)
            assert out.stdout.count(b"\n") == n, out.stderr[-500:]
            return out

        runs = {"CLI batch `sdof-id FILES --json -j2`": (2, run_cli)}
        for threads in (1, 2):
            runs[f"`identify_many(threads={threads})`"] = (
                threads, lambda th=threads: sdofid.identify_many(paths, threads=th,
                                                                 progress=False))
        clusters = []
        for workers in (1, 2):
            t0 = time.perf_counter()
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=":0")
            client = Client(cluster, set_as_default=False)
            start = time.perf_counter() - t0
            client.run(importlib.import_module, "sdofid.dask")  # every worker imports sdofid
            client.compute(sdofid.dask.identify(paths[:4])).result()
            clusters.append((cluster, client))
            runs[f"`sdofid.dask.identify`, LocalCluster({workers} worker"
                 f"{'s' if workers > 1 else ''}; started in {start:.1f} s)"] = (
                workers, lambda cl=client: cl.compute(sdofid.dask.identify(paths)).result())
        best = {name: (math.inf, math.inf, None) for name in runs}
        for _ in range(a.reps):  # interleaved: each rep runs every configuration once
            for name, (_, f) in runs.items():
                wall, cpu, out = measure(f)
                if wall < best[name][0]:
                    best[name] = (wall, cpu, out)
        for cluster, client in clusters:
            client.close()
            cluster.close()
        some = paths[::a.peer_every]
        t_peer, c_peer, peer_est = measure(lambda: peer(some))
        many = best["`identify_many(threads=2)`"][2]
        dask_frames = [v[2] for k, v in best.items() if "LocalCluster" in k]
        same = all(d.reset_index(drop=True).equals(many) for d in dask_frames)
        top = many[many.part == "record"]
        ours = list(zip(top.natural_frequency_hz, top.damping_ratio))
        acc_ours = median_rel_error(ours[::a.peer_every], truth[::a.peer_every])
        acc_peer = median_rel_error(peer_est, truth[::a.peer_every])

    t_cli = best["CLI batch `sdof-id FILES --json -j2`"][0]
    load = os.getloadavg()
    lines = ["## Batch throughput (Python, Dask)", "",
             f"{n} generated records (python/tests/records.py, seed 2: decays, FRF tables and "
             "swept sines in turn, one invalid in 25), `bench/throughput.py`: each run the "
             f"fastest of {a.reps}, the runs interleaved; the Dask clusters started beforehand "
             "and warmed (their workers had imported sdofid); the peer on every "
             f"{a.peer_every}th record, once. CPU s: of this process and its children (the "
             "CLI, the Dask workers): the work done, whatever share of the machine the run got. "
             f"Load average at the end {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on "
             f"{os.cpu_count()} cores. Dask and identify_many frames identical: {same}.", "",
             "| run | threads / workers | wall s | records/s | wall vs CLI batch | CPU s | "
             "CPU ms / record | CPU / wall |", "|---|---|---|---|---|---|---|---|"]
    for name, (cores, _) in runs.items():
        wall, cpu, _ = best[name]
        lines.append(f"| {name} | {cores} | {wall:.2f} | {n / wall:.0f} | {wall / t_cli:.2f}x | "
                     f"{cpu:.1f} | {1000 * cpu / n:.1f} | {cpu / wall:.2f} |")
    m = len(some)
    lines.append(f"| peer: loadtxt + scipy `least_squares` loop ({m} records) | 1 | {t_peer:.2f} | "
                 f"{m / t_peer:.0f} | {t_peer * n / m / t_cli:.2f}x (per record) | "
                 f"{c_peer:.1f} | {1000 * c_peer / m:.1f} | {c_peer / t_peer:.2f} |")
    lines += ["", f"Accuracy on the same {acc_ours[2]} valid records (median relative error): "
              f"sdofid f_n {acc_ours[0]:.3g} %, zeta {acc_ours[1]:.3g} %; the peer f_n "
              f"{acc_peer[0]:.3g} %, zeta {acc_peer[1]:.3g} % ({acc_peer[2]} answered).", ""]
    wall = {k: v[0] for k, v in best.items()}
    t1, t2 = wall["`identify_many(threads=1)`"], wall["`identify_many(threads=2)`"]
    d1, d2 = [v for k, v in wall.items() if "LocalCluster" in k]
    lines += [f"Scaling (wall time): identify_many 1 -> 2 threads {t1 / t2:.2f}x; Dask 1 -> 2 "
              f"workers {d1 / d2:.2f}x; Dask (2 workers) / CLI batch (-j2) {d2 / t_cli:.2f}x.", "",
              "When the machine is loaded, wall-time scaling says little: Linux groups a session's threads and processes (sched_autogroup) and gives the group a share of the CPU that does not grow with its threads; CPU / wall is that share. Compare the CPU ms per record then, and time scaling on an idle machine."]
    text = "\n".join(lines) + "\n"
    print(text)
    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
