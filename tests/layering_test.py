#!/usr/bin/python3
"""The layering of docs/DESIGN.md §4, checked over the include lines.

Usage: layering_test.py SOURCE_DIR LAYER...   (the layers bottom first, as CMakeLists.txt lists them)

Every header and source lives in a layer's folder (include/knuckle/<layer>/, src/<layer>/) and
includes knuckle headers of its own layer or of layers below it only; a test in tests/<layer>/
likewise (so a test lives in the folder of the highest layer it includes). The shared fixtures at
tests/'s top, the bindings, the fuzzers and the CLI's tests (tests/cli/: the whole program, as a
user runs it) are above every layer. MuJoCo's headers appear only in sim/ and render/, yaml-cpp's
only in scenario/. Exits 1 listing every violation. A self-test runs first: the check must fail on
a planted upward include and pass without it, so the check itself cannot rot into one that never
fails.
"""
import os
import re
import sys
import tempfile

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^">]+)[">]', re.M)
# Which layers may include a third-party header family.
ONLY_IN = {"mujoco/": {"sim", "render"}, "yaml-cpp/": {"scenario"}}


def violations(root, layers):
    rank = {name: i for i, name in enumerate(layers)}
    found = []
    # (folder, the layer of a file at its top level or below)
    trees = [("include/knuckle", None), ("src", None), ("tests", None)]
    for top, _ in trees:
        base = os.path.join(root, top)
        if not os.path.isdir(base):
            continue
        for dirpath, _, files in os.walk(base):
            rel = os.path.relpath(dirpath, base)
            first = rel.split(os.sep)[0] if rel != "." else ""
            for name in sorted(files):
                if not name.endswith((".h", ".cc")):
                    continue
                path = os.path.join(top, rel, name) if rel != "." else os.path.join(top, name)
                if first in ("python", "fuzz") or (top == "tests" and first in ("", "cli")):
                    continue  # above every layer: the bindings, shared fixtures, fuzzers and CLI tests link what they test
                if first not in rank:
                    found.append(f"{path}: not in a layer's folder (expected {top}/<layer>/, layers: {' '.join(layers)})")
                    continue
                text = open(os.path.join(root, path), encoding="utf-8").read()
                for inc in INCLUDE.findall(text):
                    for family, allowed in ONLY_IN.items():
                        if inc.startswith(family) and first not in allowed:
                            found.append(f"{path}: includes <{inc}>, which only {', '.join(sorted(allowed))} may")
                    if not inc.startswith("knuckle/"):
                        continue
                    parts = inc.split("/")
                    if len(parts) < 3 or parts[1] not in rank:
                        found.append(f"{path}: includes \"{inc}\", which is in no layer")
                    elif rank[parts[1]] > rank[first]:
                        found.append(f"{path} ({first}) includes \"{inc}\" of the layer above it: {parts[1]}")
    return found


def self_test():
    with tempfile.TemporaryDirectory() as d:
        for layer in ("low", "high"):
            os.makedirs(os.path.join(d, "include/knuckle", layer))
        open(os.path.join(d, "include/knuckle/high/h.h"), "w").write('#include "knuckle/low/l.h"\n')
        open(os.path.join(d, "include/knuckle/low/l.h"), "w").write("#pragma once\n")
        if violations(d, ["low", "high"]):
            return "the check fails on a downward include"
        open(os.path.join(d, "include/knuckle/low/l.h"), "w").write('#include "knuckle/high/h.h"\n')
        v = violations(d, ["low", "high"])
        if len(v) != 1 or "of the layer above it: high" not in v[0]:
            return f"the check does not catch a planted upward include (got {v})"
    return ""


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    if err := self_test():
        sys.exit(f"layering_test.py self-test: {err}")
    found = violations(sys.argv[1], sys.argv[2:])
    for v in found:
        print(v)
    if found:
        sys.exit(1)
    print(f"layering holds: {' < '.join(sys.argv[2:])}")


if __name__ == "__main__":
    main()
