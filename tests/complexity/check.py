#!/usr/bin/env python3
"""Function size limits for lib/ and tools/ (issue 20, item 8), measured with pmccabe.

A function may have at most MAX_LINES lines and a cyclomatic complexity (McCabe's, pmccabe's
"traditional" count) of at most MAX_COMPLEXITY. Why these numbers: a function of 80 lines is
what one screen and one reading hold; 20 independent paths is where test suites stop covering
every path (McCabe's own ceiling of 10 is meant for new code; 20 leaves room for the table-like
switches over models and kinds that read better whole).

Functions written before the limit that still exceed it are listed in legacy.txt with the size
they had: they may shrink but not grow, and a new function over the limit fails the check.
When a legacy function is brought under the limit, its line is removed (the check says so).

  check.py                # check, from anywhere in the checkout
  check.py --write-legacy # rewrite legacy.txt from the current tree (only to shrink it)
"""
import os
import re
import subprocess
import sys

MAX_LINES = 80
MAX_COMPLEXITY = 20
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
LEGACY = os.path.join(HERE, "legacy.txt")


def sources():
    out = []
    for top in ("lib", "tools"):
        for d, _, files in os.walk(os.path.join(ROOT, top)):
            out += [os.path.join(d, f) for f in files if f.endswith((".cpp", ".hpp", ".h"))]
    return sorted(out)


def measure():
    """{(file, function): (lines, complexity)} for every function pmccabe sees."""
    p = subprocess.run(["pmccabe"] + sources(), capture_output=True, text=True, check=True)
    res = {}
    for line in p.stdout.splitlines():
        m = re.match(r"(\d+)\s+(\d+)\s+(\d+)\s+(\d+)\s+(\d+)\s+(.+)\((\d+)\):\s+(.+)$", line)
        if not m:
            continue
        complexity, lines = int(m.group(2)), int(m.group(5))
        key = (os.path.relpath(m.group(6), ROOT), m.group(8).strip())
        old = res.get(key, (0, 0))  # overloads: the largest
        res[key] = (max(old[0], lines), max(old[1], complexity))
    return res


def read_legacy():
    caps = {}
    if os.path.exists(LEGACY):
        for line in open(LEGACY):
            if line.strip() and not line.startswith("#"):
                lines, complexity, f, name = line.rstrip("\n").split("\t")
                caps[(f, name)] = (int(lines), int(complexity))
    return caps


def over(size):
    return size[0] > MAX_LINES or size[1] > MAX_COMPLEXITY


def main():
    sizes = measure()
    if "--write-legacy" in sys.argv:
        with open(LEGACY, "w") as out:
            out.write("# lines\tcomplexity\tfile\tfunction: legacy functions over the limit "
                      "(tests/complexity/check.py); they may only shrink\n")
            for key, size in sorted(sizes.items(), key=lambda kv: (-kv[1][0], kv[0])):
                if over(size):
                    out.write("%d\t%d\t%s\t%s\n" % (size[0], size[1], key[0], key[1]))
        return 0
    caps, bad, notes = read_legacy(), [], []
    for key, size in sorted(sizes.items()):
        cap = caps.get(key)
        if cap is None and over(size):
            bad.append("%s: %s has %d lines, complexity %d (limit %d / %d)" %
                       (key[0], key[1], size[0], size[1], MAX_LINES, MAX_COMPLEXITY))
        elif cap is not None and (size[0] > cap[0] or size[1] > cap[1]):
            bad.append("%s: %s grew to %d lines, complexity %d (legacy cap %d / %d)" %
                       (key[0], key[1], size[0], size[1], cap[0], cap[1]))
        elif cap is not None and not over(size):
            notes.append("%s: %s is now within the limit: remove it from legacy.txt" % key)
    for key in sorted(set(caps) - set(sizes)):
        notes.append("%s: %s no longer exists: remove it from legacy.txt" % key)
    for n in notes:
        print("note: " + n)
    for b in bad:
        print("FAIL: " + b)
    print("%d passed, %d failed" % (len(sizes) - len(bad), len(bad)))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
