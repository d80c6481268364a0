#!/usr/bin/env python3
"""A small mutation pass: would the test suite notice a real bug?

Each mutant in scripts/mutants.json changes one line of the engine or the workspace the way a
real bug would (a flipped comparison, a dropped term). For each, the script applies the change,
builds the named test targets, runs the named tests, and restores the file, whatever happens.
A mutant is caught when a test fails; one that does not compile is reported and not counted.
Before any mutation it runs each test selection once unchanged, which must pass.

    scripts/mutation_pass.py [--build build/release] [--only ID,...] [--out REPORT.md]

Run it on a clean tree with a configured build (scripts/test.sh makes one); the tests that
need an X server run under xvfb-run as in CI. Takes about a minute per mutant on 2 cores.
"""

import argparse
import json
import pathlib
import re
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent


def run(command, cwd=ROOT, timeout=1800):
    result = subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    return result.returncode, result.stdout + result.stderr


def build(build_dir, targets):
    return run(["ninja", "-C", str(build_dir), "-j2", *targets])


def ctest(build_dir, tests):
    code, output = run(["xvfb-run", "-a", "-s", "-screen 0 1920x1080x24", "ctest", "--test-dir",
                        str(build_dir), "-j2", "--timeout", "600", "-R", tests])
    if "No tests were found" in output:
        return None, output
    failed = re.findall(r"^\s*\d+ - (.+?) \([^()]*\)\s*$", output, re.M)
    return code, failed if code != 0 else []


def line_of(text, snippet):
    return text[:text.index(snippet)].count("\n") + 1


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default="build/release", type=pathlib.Path)
    parser.add_argument("--list", default=ROOT / "scripts/mutants.json", type=pathlib.Path)
    parser.add_argument("--only", default="", help="comma-separated mutant ids")
    parser.add_argument("--out", type=pathlib.Path, help="write the markdown table here")
    args = parser.parse_args()
    build_dir = args.build if args.build.is_absolute() else ROOT / args.build

    mutants = json.loads(args.list.read_text())
    if args.only:
        wanted = set(args.only.split(","))
        mutants = [m for m in mutants if m["id"] in wanted]
    for m in mutants:
        count = (ROOT / m["file"]).read_text().count(m["original"])
        if count != 1:
            sys.exit(f"{m['id']}: {m['file']}: the original text occurs {count} times, not once")

    targets = sorted({t for m in mutants for t in m["targets"]})
    code, output = build(build_dir, targets)
    if code != 0:
        sys.exit("the unchanged tree does not build:\n" + output[-3000:])
    for tests in sorted({m["tests"] for m in mutants}):
        code, failed = ctest(build_dir, tests)
        if code is None:
            sys.exit(f"no test matches {tests!r}")
        if code != 0:
            sys.exit(f"the unchanged tree fails {tests!r}: {failed}")

    rows = []
    for m in mutants:
        path = ROOT / m["file"]
        original = path.read_text()
        line = line_of(original, m["original"])
        start = time.monotonic()
        try:
            path.write_text(original.replace(m["original"], m["mutated"], 1))
            code, output = build(build_dir, m["targets"])
            if code != 0:
                verdict, by = "does not compile", ""
            else:
                code, failed = ctest(build_dir, m["tests"])
                verdict = "caught" if code != 0 else "survived"
                by = ", ".join(failed[:3]) + (" ..." if len(failed) > 3 else "")
        finally:
            path.write_text(original)
        seconds = time.monotonic() - start
        rows.append((m, line, verdict, by))
        print(f"{m['id']:16} {verdict:16} {seconds:5.0f} s  {m['file']}:{line}  {by}", flush=True)
    build(build_dir, targets)  # the binaries of the unchanged tree again

    counted = [r for r in rows if r[2] != "does not compile"]
    caught = sum(1 for r in counted if r[2] == "caught")
    table = ["| mutant | where | the bug | verdict | first tests that failed |",
             "|---|---|---|---|---|"]
    for m, line, verdict, by in rows:
        table.append(f"| {m['id']} | `{m['file']}:{line}` | {m['what']} | {verdict} | {by} |")
    table.append("")
    table.append(f"Caught {caught} of {len(counted)} mutants that compile.")
    report = "\n".join(table) + "\n"
    print(report)
    if args.out:
        args.out.write_text(report)
    return 0 if caught == len(counted) else 1


if __name__ == "__main__":
    sys.exit(main())
