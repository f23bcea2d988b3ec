#!/usr/bin/python3
"""Compares two folders written by scripts/golden/run-commands.sh, number by number.

    compare-outputs.py OLD NEW [--rtol R]

Every file must be in both. JSON and CSV files are compared value by value: text exactly,
numbers exactly (or within R relative, --rtol); other text files (stdout, stderr, exit codes,
gnuplot scripts, view.html) line by line; pictures byte by byte. What is not the same from one
run to the next of one binary is left out, and only that: the measured times (keys and
columns named below) and, in text, the numbers beside a time unit. Each folder's own path is
replaced by OUT before comparing, since outputs name the files they read. Text inside JSON
and CSV files is compared exactly (but for that path).

Exit 0 when everything is the same; 1 with a list of the differences otherwise.
"""
import argparse
import csv
import io
import json
import math
import os
import re
import sys

# Keys (JSON) and columns (CSV) that hold measured times or rates, or what depends on them.
TIMING_KEYS = re.compile(
    r"^(wall_seconds|branch_seconds|start_seconds|seconds|samples_per_second|rate|"
    r"wall_seconds_.*|.*_wall_seconds|cpu_seconds|elapsed_seconds|started|finished|timestamp)$")
# Numbers beside a time unit in printed text ("0.0123 s", "12.3 ms", "101.5 samples/s").
TIMING_TEXT = re.compile(r"(?<![\w.])[-+]?[0-9][0-9.e+-]*( ?(s|ms|us|samples/s|/s)\b)")
ETA_TEXT = re.compile(r"ETA [0-9.]+ s")


def masked_text(text, root):
    text = text.replace(root, "OUT")
    text = ETA_TEXT.sub("ETA # s", text)
    return TIMING_TEXT.sub(r"#\1", text)


def number(s):
    try:
        return float(s)
    except ValueError:
        return None


class Comparer:
    def __init__(self, old_root, new_root, rtol):
        self.old_root, self.new_root, self.rtol = old_root, new_root, rtol
        self.differences = []
        self.values = 0

    def differ(self, where, what):
        self.differences.append(f"{where}: {what}")

    def same_number(self, a, b):
        self.values += 1
        if isinstance(a, bool) or isinstance(b, bool):
            return a == b
        if math.isnan(a) and math.isnan(b):
            return True
        if a == b:
            return True
        return self.rtol > 0 and abs(a - b) <= self.rtol * max(abs(a), abs(b))

    def json_values(self, where, a, b):
        if isinstance(a, dict) and isinstance(b, dict):
            for k in sorted(set(a) | set(b)):
                if TIMING_KEYS.match(k):
                    continue
                if k not in a or k not in b:
                    self.differ(where, f"key '{k}' only in {'new' if k in b else 'old'}")
                    continue
                self.json_values(f"{where}.{k}", a[k], b[k])
        elif isinstance(a, list) and isinstance(b, list):
            if len(a) != len(b):
                self.differ(where, f"{len(a)} vs {len(b)} elements")
                return
            for i, (x, y) in enumerate(zip(a, b)):
                self.json_values(f"{where}[{i}]", x, y)
        elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and \
                not isinstance(a, bool) and not isinstance(b, bool):
            if not self.same_number(float(a), float(b)):
                self.differ(where, f"{a!r} vs {b!r}")
        elif isinstance(a, str) and isinstance(b, str):
            self.values += 1
            if a.replace(self.old_root, "OUT") != b.replace(self.new_root, "OUT"):
                self.differ(where, f"{a!r} vs {b!r}")
        elif a != b:
            self.differ(where, f"{a!r} vs {b!r}")

    def csv_rows(self, where, a_text, b_text):
        a = list(csv.reader(io.StringIO(a_text)))
        b = list(csv.reader(io.StringIO(b_text)))
        if not a or not b:
            if a != b:
                self.differ(where, "one file is empty")
            return
        if a[0] != b[0]:
            self.differ(where, f"header {a[0]} vs {b[0]}")
            return
        if len(a) != len(b):
            self.differ(where, f"{len(a) - 1} vs {len(b) - 1} rows")
            return
        skip = {i for i, name in enumerate(a[0]) if TIMING_KEYS.match(name)}
        for r, (ra, rb) in enumerate(zip(a[1:], b[1:]), start=2):
            if len(ra) != len(rb):
                self.differ(f"{where}:{r}", f"{len(ra)} vs {len(rb)} fields")
                continue
            for c, (x, y) in enumerate(zip(ra, rb)):
                if c in skip:
                    continue
                nx, ny = number(x), number(y)
                if nx is not None and ny is not None:
                    ok = self.same_number(nx, ny)
                else:
                    self.values += 1
                    ok = x.replace(self.old_root, "OUT") == y.replace(self.new_root, "OUT")
                if not ok:
                    self.differ(f"{where}:{r} {a[0][c] if c < len(a[0]) else c}", f"{x!r} vs {y!r}")

    def text_lines(self, where, a_text, b_text):
        a = masked_text(a_text, self.old_root).splitlines()
        b = masked_text(b_text, self.new_root).splitlines()
        for i in range(max(len(a), len(b))):
            x = a[i] if i < len(a) else "<none>"
            y = b[i] if i < len(b) else "<none>"
            if x != y:
                self.differ(f"{where}:{i + 1}", f"\n    old: {x}\n    new: {y}")

    def file(self, rel):
        pa, pb = os.path.join(self.old_root, rel), os.path.join(self.new_root, rel)
        if rel.endswith(".png"):
            with open(pa, "rb") as fa, open(pb, "rb") as fb:
                if fa.read() != fb.read():
                    self.differ(rel, "pictures differ")
            return
        with open(pa, encoding="utf-8", errors="replace") as fa, open(pb, encoding="utf-8", errors="replace") as fb:
            ta, tb = fa.read(), fb.read()
        if rel.endswith(".json"):
            try:
                ja, jb = json.loads(ta), json.loads(tb)
            except json.JSONDecodeError as e:
                self.differ(rel, f"not JSON ({e})")
                return
            self.json_values(rel, ja, jb)
        elif rel.endswith(".csv"):
            self.csv_rows(rel, ta, tb)
        else:
            self.text_lines(rel, ta, tb)


def files_under(root):
    out = set()
    for d, _, names in os.walk(root):
        for n in names:
            out.add(os.path.relpath(os.path.join(d, n), root))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--rtol", type=float, default=0.0, help="relative tolerance on numbers (default 0: equal)")
    a = ap.parse_args()
    old, new = os.path.realpath(a.old), os.path.realpath(a.new)
    cmp = Comparer(old, new, a.rtol)
    fa, fb = files_under(old), files_under(new)
    for rel in sorted(fa - fb):
        cmp.differ(rel, "only in old")
    for rel in sorted(fb - fa):
        cmp.differ(rel, "only in new")
    both = sorted(fa & fb)
    for rel in both:
        cmp.file(rel)
    print(f"{len(both)} files in both, {cmp.values} values compared, {len(cmp.differences)} differences")
    for d in cmp.differences[:200]:
        print("  " + d)
    if len(cmp.differences) > 200:
        print(f"  ... and {len(cmp.differences) - 200} more")
    return 0 if not cmp.differences else 1


if __name__ == "__main__":
    sys.exit(main())
