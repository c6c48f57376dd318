#!/usr/bin/python3
"""No source file grows past what a reader takes in at once.

Usage: check_sizes.py SOURCE_DIR. Every .cpp and .hpp file of the project's code and tests
is at most 600 lines, or at most 800 when docs/performance.md's table "Files over 600
lines" names it (with the reason it stays whole). Prints each file over its limit.
"""
import os
import re
import sys

FOLDERS = ("core", "engine", "runfile", "render", "report", "app", "bench", "tests")
SOFT, HARD = 600, 800


def justified(source):
    """The files named in performance.md's section "Files over 600 lines"."""
    with open(os.path.join(source, "docs", "performance.md"), encoding="utf-8") as f:
        text = f.read()
    section = text.split("## Files over 600 lines", 1)[-1].split("\n## ", 1)[0]
    return set(re.findall(r"`([\w./-]+\.[ch]pp)`", section))


def main():
    source = sys.argv[1]
    allowed = justified(source)
    bad = 0
    for folder in FOLDERS:
        for root, _, files in os.walk(os.path.join(source, folder)):
            for name in sorted(files):
                if not name.endswith((".cpp", ".hpp")):
                    continue
                path = os.path.join(root, name)
                rel = os.path.relpath(path, source)
                with open(path, encoding="utf-8") as f:
                    lines = sum(1 for _ in f)
                limit = HARD if rel in allowed else SOFT
                if lines > limit:
                    bad += 1
                    print(f"{rel}: {lines} lines, over {limit}")
    print(f"{bad} files over their limit")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
