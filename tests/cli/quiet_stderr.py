#!/usr/bin/env python3
"""`sdof-id FILE -q` writes nothing to stderr but its own error lines ("sdof-id: ...") on every
golden record (sample records, shared cases with their options, real records, field cases):
no Ceres/glog line ever (issue 23, item 3).

  quiet_stderr.py SDOF_ID
"""
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "golden"))
import golden  # noqa: E402  (the record list and the project root)


def main():
    binary = os.path.abspath(sys.argv[1])
    bad, n = [], 0
    for name, path, args, _ in golden.records():
        for extra in ([], ["--json"]):
            n += 1
            p = subprocess.run([binary, path, "-q"] + extra + args, cwd=golden.ROOT,
                               stdin=subprocess.DEVNULL, capture_output=True, timeout=300)
            other = [l for l in p.stderr.decode("utf-8", "replace").splitlines()
                     if l and not l.startswith("sdof-id")]
            if other:
                bad.append("%s %s: %r" % (name, " ".join(extra), other[0][:120]))
    for b in bad:
        print(b)
    print("%d passed, %d failed" % (n - len(bad), len(bad)))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
