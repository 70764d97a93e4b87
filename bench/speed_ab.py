#!/usr/bin/env python3
"""Two builds of sdof-id side by side on the same files (a refactoring must not make it slower):
alternating runs of `sdof-id FILE --json`, wall and CPU (user + system) time of the child from
os.wait4, best and median of R runs each. The section "Refactoring checks" of bench/RESULTS.md
was written from it (by hand; bench/run_all.sh keeps the section).

  bench/speed_ab.py OLD_SDOF_ID NEW_SDOF_ID RUNS FILE...

Files: e.g. the 2 M-sample decays of bench_speed --sizes 2000000 --keep-files --tmpdir DIR."""
import os, sys, time, statistics, subprocess
old, new, reps = sys.argv[1], sys.argv[2], int(sys.argv[3])
files = sys.argv[4:]
def run(binary, f):
    t0 = time.perf_counter()
    pid = os.posix_spawn(binary, [binary, f, "--json"], os.environ,
                         file_actions=[(os.POSIX_SPAWN_OPEN, 1, "/dev/null", os.O_WRONLY, 0)])
    _, status, ru = os.wait4(pid, 0)
    wall = time.perf_counter() - t0
    assert os.waitstatus_to_exitcode(status) == 0, (binary, f, status)
    return wall, ru.ru_utime + ru.ru_stime
for f in files:
    res = {"old": [], "new": []}
    for r in range(reps):
        for name, b in (("old", old), ("new", new)) if r % 2 == 0 else (("new", new), ("old", old)):
            res[name].append(run(b, f))
    line = [os.path.basename(f)]
    for name in ("old", "new"):
        w = [x[0] for x in res[name]]; c = [x[1] for x in res[name]]
        line.append(f"{name}: wall best {min(w):.3f} median {statistics.median(w):.3f}, CPU best {min(c):.3f} median {statistics.median(c):.3f}")
    wo = min(x[0] for x in res["old"]); wn = min(x[0] for x in res["new"])
    co = statistics.median(x[1] for x in res["old"]); cn = statistics.median(x[1] for x in res["new"])
    line.append(f"new/old wall(best) {wn/wo:.3f}, CPU(median) {cn/co:.3f}")
    print(" | ".join(line), flush=True)
