#!/usr/bin/python3
"""Compares two `knuckle sweep` folders: the same files, and every CSV equal in every column but
the times.

    compare_sweep_csv.py EXPECTED_DIR ACTUAL_DIR

Columns are matched by name. A time is wall-clock seconds of this run on this machine: the columns
named planning_s or wall_s, alone or with _mean / _sd (trials.csv, table1.csv, fig7.csv,
fig8.csv, noise.csv), and noise.csv's planning_ms_per_step. Every other column, the paper's reference times included, must be equal as written.
Exit 0 if equal; 1 with each difference (file, line, column, both values) otherwise; 2 on bad use.
"""
import csv
import os
import re
import sys

TIME_COLUMN = re.compile(r"^((planning|wall)_s(_mean|_sd)?|planning_ms_per_step)$")
MAX_REPORTED = 20


def files(d):
    return sorted(f for f in os.listdir(d) if not f.startswith("."))


def read(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.reader(f))


def compare_csv(name, a_path, b_path, out):
    a, b = read(a_path), read(b_path)
    if not a or not b:
        out.append(f"{name}: empty ({a_path if not a else b_path})")
        return set()
    if a[0] != b[0]:
        out.append(f"{name}: header differs:\n  {','.join(a[0])}\n  {','.join(b[0])}")
        return set()
    if len(a) != len(b):
        out.append(f"{name}: {len(a) - 1} rows in {a_path}, {len(b) - 1} in {b_path}")
        return set()
    header = a[0]
    skipped = {c for c in header if TIME_COLUMN.match(c)}
    for line, (ra, rb) in enumerate(zip(a[1:], b[1:]), start=2):
        if len(ra) != len(header) or len(rb) != len(header):
            out.append(f"{name}: line {line}: {len(ra)} and {len(rb)} fields, the header has {len(header)}")
            continue
        for col, va, vb in zip(header, ra, rb):
            if col not in skipped and va != vb:
                out.append(f"{name}: line {line}, column '{col}': {va} (expected) != {vb}")
    return skipped


def main():
    if len(sys.argv) != 3 or not all(os.path.isdir(d) for d in sys.argv[1:]):
        print("usage: compare_sweep_csv.py EXPECTED_DIR ACTUAL_DIR (two folders)", file=sys.stderr)
        return 2
    a_dir, b_dir = sys.argv[1:]
    diffs = []
    a_files, b_files = files(a_dir), files(b_dir)
    if a_files != b_files:
        diffs.append(f"the folders hold different files: only in {a_dir}: {sorted(set(a_files) - set(b_files))}, "
                     f"only in {b_dir}: {sorted(set(b_files) - set(a_files))}")
    csvs = [f for f in a_files if f.endswith(".csv") and f in b_files]
    if not csvs:
        diffs.append(f"no CSV files to compare in {a_dir}")
    skipped = set()
    for f in csvs:
        skipped |= compare_csv(f, os.path.join(a_dir, f), os.path.join(b_dir, f), diffs)
    if diffs:
        for d in diffs[:MAX_REPORTED]:
            print(d, file=sys.stderr)
        if len(diffs) > MAX_REPORTED:
            print(f"... and {len(diffs) - MAX_REPORTED} more differences", file=sys.stderr)
        return 1
    print(f"equal: {', '.join(csvs)} (times not compared: {', '.join(sorted(skipped))})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
