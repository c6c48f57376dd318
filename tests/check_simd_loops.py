#!/usr/bin/env python3
"""Every `#pragma omp simd` loop of the engine is vectorised (docs/build.md).

A loop GCC cannot vectorise still compiles and runs, only slower: on a machine without
AVX-512 the kernel ran scalar for sessions without anyone seeing it. This recompiles each
engine source that holds (or includes) such a loop, with the build's own command from
compile_commands.json plus -fopt-info-vec-all, and asks of every pragma at line L that the
compiler reported a vectorised loop in lines L..L+3 and no loop it could not vectorise
there (GCC places the report on the loop or on a statement of its body).

usage: check_simd_loops.py BUILD_DIR SOURCE_DIR ARCH   (exit 77: skipped)
"""
import json
import os
import re
import shlex
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

WINDOW = 3


def pragma_lines(path):
    with open(path, encoding="utf-8") as f:
        return [n for n, line in enumerate(f, 1) if line.lstrip().startswith("#pragma omp simd")]


def report(entry):
    args = shlex.split(entry["command"])
    if "-o" in args:  # the object is not needed
        k = args.index("-o")
        args[k + 1] = os.devnull
    args.append("-fopt-info-vec-all")
    done = subprocess.run(args, cwd=entry["directory"], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"compiling {entry['file']} failed:\n{done.stderr[-2000:]}")
    return done.stderr


def main():
    build, source, arch = sys.argv[1:4]
    if arch != "native":
        print(f"skipped: GCC 12 does not vectorise the {arch} build (docs/build.md)")
        return 77
    engine = os.path.join(source, "engine")
    loops = {}  # file name -> pragma lines
    for name in sorted(os.listdir(engine)):
        if name.endswith((".cpp", ".hpp")) and name != "simd_math.hpp":
            lines = pragma_lines(os.path.join(engine, name))
            if lines:
                loops[name] = lines
    headers = [h for h in loops if h.endswith(".hpp")]
    with open(os.path.join(build, "compile_commands.json"), encoding="utf-8") as f:
        commands = json.load(f)
    entries = []
    for e in commands:
        if os.path.dirname(os.path.abspath(e["file"])) != os.path.abspath(engine):
            continue
        with open(e["file"], encoding="utf-8") as f:
            text = f.read()
        if os.path.basename(e["file"]) in loops or any(f'engine/{h}"' in text for h in headers):
            entries.append(e)
    with ThreadPoolExecutor(max_workers=2) as pool:
        output = "".join(pool.map(report, entries))
    vectorised, missed = set(), set()
    for m in re.finditer(r"([\w./-]+):(\d+):\d+: (optimized: loop vectorized|missed: couldn't vectorize loop)", output):
        key = (os.path.basename(m.group(1)), int(m.group(2)))
        (vectorised if m.group(3).startswith("optimized") else missed).add(key)
    bad = 0
    for name, lines in loops.items():
        for line in lines:
            window = [(name, line + d) for d in range(WINDOW + 1)]
            ok = any(w in vectorised for w in window)
            failed = [w[1] for w in window if w in missed]
            if not ok or failed:
                bad += 1
                why = f"not vectorised at line {failed[0]}" if failed else "no vectorised loop reported"
                print(f"engine/{name}:{line}: the omp simd loop is {why}")
    total = sum(len(v) for v in loops.values())
    print(f"{total - bad} of {total} omp simd loops vectorised ({len(entries)} sources compiled)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
