#!/usr/bin/python3
"""Lists the C++ functions longer than a limit, longest first.

    long_functions.py [--limit N] [FOLDER ...]      (default: 80 lines; src tools include)

A function is a line at column 0 (or at indent 2 in a struct or class opened at column 0) that
holds '(' and no ';', whose block opens on it or a following line and ends at the next '}' at the
same indent; its length counts from that line to the closing brace. Lambdas count in the function
that holds them. A heuristic, for reading: declarative tables (the scenario schema) are long on
purpose.
"""
import argparse
import os
import re

CONTROL = {"if", "for", "while", "switch", "else", "do", "catch", "return", "try", "namespace", "using",
           "static_assert", "extern"}


def is_header(text):
    t = text.strip()
    if not t or t[0] in "#/}{" or ";" in t or "(" not in t:
        return False
    return re.split(r"[\s(]", t)[0] not in CONTROL


def functions(path):
    lines = open(path, encoding="utf-8", errors="replace").read().split("\n")
    found = []

    def scan(i, end, indent):
        while i < end:
            line = lines[i]
            if line.startswith(indent) and len(line) > len(indent) and not line[len(indent)].isspace():
                text = line[len(indent):]
                if indent == "" and re.match(r"(struct|class|union)\s+\w+[^;]*$", text):
                    j = i
                    while j < end and "{" not in lines[j]:
                        j += 1
                    k = j + 1
                    while k < end and not lines[k].startswith("};"):
                        k += 1
                    scan(j + 1, k, "  ")
                    i = k + 1
                    continue
                if is_header(text):
                    j = i
                    while j < end and "{" not in lines[j] and ";" not in lines[j]:
                        j += 1
                    if j < end and "{" in lines[j] and ";" not in lines[j].split("{")[0]:
                        if lines[j].rstrip().endswith("}"):
                            i = j + 1
                            continue
                        k = j + 1
                        while k < end and not lines[k].startswith(indent + "}"):
                            k += 1
                        found.append((k - i + 1, i + 1, re.sub(r"\s+", " ", text.strip())[:80]))
                        i = k + 1
                        continue
            i += 1

    scan(0, len(lines), "")
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--limit", type=int, default=80)
    ap.add_argument("folders", nargs="*", default=["src", "tools", "include"])
    a = ap.parse_args()
    rows = []
    for folder in a.folders:
        for d, _, files in os.walk(folder):
            for f in files:
                if f.endswith((".cc", ".h", ".cpp", ".hpp")):
                    p = os.path.join(d, f)
                    rows += [(n, p, line, name) for n, line, name in functions(p)]
    for n, p, line, name in sorted(rows, reverse=True):
        if n > a.limit:
            print(f"{n:5d} {p}:{line} {name}")


if __name__ == "__main__":
    main()
