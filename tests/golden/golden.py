#!/usr/bin/env python3
"""Golden outputs of the sdof-id command line: every record of sample_records/, ../shared/cases/,
../shared/real_records/ and ../shared/field_cases/, as JSON, as the text report, and (for the
sample and real records and a few cases) as the SVG plot; a batch with --summary and --report.

  golden.py SDOF_ID record   # write tests/golden/expected/ from this binary
  golden.py SDOF_ID check    # compare this binary's outputs with tests/golden/expected/

Every command runs from the project root with paths relative to it (../shared beside it, as in
CI), so the outputs do not depend on where the checkout lies. Only the stderr lines the tool
itself prints ("sdof-id: ...") are kept. A change of behaviour is recorded on purpose with
`record`, in the commit that makes it, where the diff of expected/ shows what moved.
"""
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
EXPECTED = os.path.join(ROOT, "tests", "golden", "expected")
SHARED = os.path.join("..", "shared")


def records():
    """(name, path relative to ROOT, args, plot?) for every golden record."""
    out = []
    for f in sorted(os.listdir(os.path.join(ROOT, "sample_records"))):
        if f.endswith(".csv"):
            out.append(("sample_" + f, os.path.join("sample_records", f), [], True))
    cases = os.path.join(ROOT, SHARED, "cases")
    manifest = json.load(open(os.path.join(cases, "manifest.json")))
    for c in (manifest["cases"] if isinstance(manifest, dict) else manifest):
        plot = c["file"] in ("decay_00.csv", "frf_receptance.csv", "sweep_force_disp.csv",
                             "overdamped.csv", "decay_second_mode.csv")
        out.append(("case_" + c["file"], os.path.join(SHARED, "cases", c["file"]),
                    list(c.get("args", [])), plot))
    real = os.path.join(ROOT, SHARED, "real_records")
    for sub in ("free_decay", "frf", "uff"):
        d = os.path.join(real, sub)
        if not os.path.isdir(d):
            continue
        for f in sorted(os.listdir(d)):
            if f.endswith((".csv", ".uff")):
                out.append(("real_" + sub + "_" + f, os.path.join(SHARED, "real_records", sub, f),
                            [], True))
    field = os.path.join(ROOT, SHARED, "field_cases")
    if os.path.isdir(field):
        for f in sorted(os.listdir(field)):
            if f.endswith((".csv", ".uff")):
                out.append(("field_" + f, os.path.join(SHARED, "field_cases", f), [], False))
    return out


def run(binary, args):
    p = subprocess.run([binary] + args, cwd=ROOT, stdin=subprocess.DEVNULL,
                       capture_output=True, timeout=300)
    err = [l for l in p.stderr.decode("utf-8", "replace").splitlines() if l.startswith("sdof-id")]
    return ("exit: %d\n--- stdout\n%s--- stderr\n%s" %
            (p.returncode, p.stdout.decode("utf-8", "replace"), "".join(l + "\n" for l in err)))


def outputs(binary):
    """name -> content of every golden output of `binary`."""
    res = {}
    tmp = tempfile.mkdtemp(prefix="sdofid-golden-")
    recs = records()
    for name, path, args, plot in recs:
        res[name + ".json.txt"] = run(binary, [path, "--json"] + args)
        res[name + ".text.txt"] = run(binary, [path] + args)
        if plot:
            svg = os.path.join(tmp, name + ".svg")
            run(binary, [path, "-q", "--plot", svg] + args)
            res[name + ".svg"] = open(svg).read() if os.path.exists(svg) else "(no plot)\n"
    batch = [p for n, p, a, _ in recs if n.startswith("sample_") or n.startswith("real_")]
    summary, report = os.path.join(tmp, "summary.csv"), os.path.join(tmp, "report.html")
    res["batch.txt"] = run(binary, batch + ["-q", "-j", "1", "--summary", summary,
                                            "--report", report])
    for f in (summary, report):
        res["batch_" + os.path.basename(f) + ".txt"] = open(f).read() if os.path.exists(f) else ""
    return res


def main():
    if len(sys.argv) != 3 or sys.argv[2] not in ("record", "check"):
        print(__doc__)
        return 2
    binary, mode = os.path.abspath(sys.argv[1]), sys.argv[2]
    res = outputs(binary)
    if mode == "record":
        os.makedirs(EXPECTED, exist_ok=True)
        for f in os.listdir(EXPECTED):
            os.remove(os.path.join(EXPECTED, f))
        for name, content in res.items():
            with open(os.path.join(EXPECTED, name), "w") as f:
                f.write(content)
        print("recorded %d golden outputs in %s" % (len(res), EXPECTED))
        return 0
    expected = set(os.listdir(EXPECTED))
    bad = []
    for name, content in sorted(res.items()):
        if name not in expected:
            bad.append(name + ": new (not in expected/)")
        elif open(os.path.join(EXPECTED, name)).read() != content:
            bad.append(name + ": differs")
    bad += [n + ": expected but not produced" for n in sorted(expected - set(res))]
    for b in bad:
        print(b)
    print("%d passed, %d failed" % (len(res) - len(bad), len(bad)))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
