#!/usr/bin/env python3
"""Mutation testing of genu (tests/mutation/catalogue.toml, docs/verification.md).

Applies each mutation of the catalogue to the checkout in turn, rebuilds the test binaries it
names in an existing build directory (incrementally), runs them, and restores the source file.
A mutation is *killed* when a test fails or the mutant does not build, and *survived* when every
named test passes. The source file is restored even if the run is interrupted.

  tests/mutation/run.py                       # every mutation, build/
  tests/mutation/run.py --only gyroscopic-sign,body-weight-halved
  tests/mutation/run.py --sample 3 --rotate "$(git rev-parse HEAD)"   # CI's rotating sample
  tests/mutation/run.py --budget-s 600 --markdown out.md
  tests/mutation/run.py --check               # only that every entry still applies

A mutation may carry `equivalent = "why"` in the catalogue when it cannot change any result the
suite could see; its survival is then expected. Exits 1 if any other mutation that ran
survived, 2 on bad input (an unknown id, a find text that is not present exactly once), 0
otherwise.
"""
import argparse
import hashlib
import os
import subprocess
import sys
import time
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def load(path):
    with open(path, "rb") as f:
        entries = tomllib.load(f).get("mutation", [])
    seen = set()
    for i, m in enumerate(entries):
        for key in ("id", "file", "find", "replace", "kind", "tests"):
            if key not in m:
                sys.exit(f"run.py: mutation {i + 1} of {path} lacks '{key}'")
        if m["id"] in seen:
            sys.exit(f"run.py: mutation id '{m['id']}' appears twice in {path}")
        seen.add(m["id"])
    return entries


def check(m):
    with open(os.path.join(ROOT, m["file"]), encoding="utf-8") as f:
        text = f.read()
    n = text.count(m["find"])
    if n != 1:
        print(f"run.py: mutation '{m['id']}': its find text occurs {n} times in {m['file']} "
              "(must be exactly once)", file=sys.stderr)
        sys.exit(2)
    return text


def run_one(m, build, timeout_s):
    path = os.path.join(ROOT, m["file"])
    original = check(m)
    start = time.monotonic()
    try:
        with open(path, "w", encoding="utf-8") as f:
            f.write(original.replace(m["find"], m["replace"], 1))
        targets = [os.path.basename(t) for t in m["tests"]]
        b = subprocess.run(["cmake", "--build", build, "--target", *targets],
                           capture_output=True, text=True)
        if b.returncode != 0:
            return "killed", "does not build", time.monotonic() - start
        for t in m["tests"]:
            exe = os.path.join(build, "tests", t)
            try:
                r = subprocess.run([exe, "--gtest_brief=1"], capture_output=True, text=True,
                                   timeout=timeout_s, cwd=ROOT)
            except subprocess.TimeoutExpired:
                return "killed", f"{t} timed out after {timeout_s} s", time.monotonic() - start
            if r.returncode != 0:
                failed = [line.split("]", 1)[1].strip().split(" ")[0]
                          for line in r.stdout.splitlines() if line.startswith("[  FAILED  ]")
                          and "listed below" not in line and "," not in line]
                first = ", ".join(sorted(set(failed))[:3]) or f"exit {r.returncode}"
                return "killed", f"{t}: {first}", time.monotonic() - start
        return "survived", "every named test passes", time.monotonic() - start
    finally:
        with open(path, "w", encoding="utf-8") as f:
            f.write(original)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--catalogue", default=os.path.join(ROOT, "tests", "mutation", "catalogue.toml"))
    p.add_argument("--build", default=os.path.join(ROOT, "build"))
    p.add_argument("--only", default="", help="comma-separated mutation ids")
    p.add_argument("--sample", type=int, default=0, help="run this many, chosen by --rotate")
    p.add_argument("--rotate", default="", help="a key (e.g. the commit) that picks the sample")
    p.add_argument("--budget-s", type=float, default=0.0,
                   help="stop starting new mutations after this many seconds (0: no limit)")
    p.add_argument("--timeout-s", type=float, default=900.0, help="per test binary")
    p.add_argument("--markdown", default="", help="also write the table to this file")
    p.add_argument("--check", action="store_true",
                   help="only check that every entry's find text occurs exactly once; build nothing")
    a = p.parse_args()

    entries = load(a.catalogue)
    for m in entries:
        check(m)
    if a.check:
        print(f"run.py: all {len(entries)} mutations apply")
        return 0
    if a.only:
        ids = [s.strip() for s in a.only.split(",") if s.strip()]
        unknown = [i for i in ids if i not in {m["id"] for m in entries}]
        if unknown:
            print(f"run.py: --only names unknown mutations: {', '.join(unknown)}", file=sys.stderr)
            return 2
        entries = [m for m in entries if m["id"] in ids]
    if a.sample > 0:
        # A window of the catalogue that moves with the key, so successive commits cover it all.
        offset = int(hashlib.sha256(a.rotate.encode()).hexdigest(), 16) % len(entries)
        entries = [entries[(offset + k) % len(entries)] for k in range(min(a.sample, len(entries)))]

    rows, start = [], time.monotonic()
    for m in entries:
        if a.budget_s > 0 and time.monotonic() - start > a.budget_s:
            print(f"run.py: budget of {a.budget_s:.0f} s spent; {len(entries) - len(rows)} not run")
            break
        verdict, why, seconds = run_one(m, a.build, a.timeout_s)
        rows.append((m, verdict, why, seconds))
        print(f"{verdict:8s} {m['id']:45s} {seconds:6.0f} s  {why}", flush=True)
    # Restored sources: rebuild the named targets so the build matches the checkout again.
    targets = sorted({os.path.basename(t) for m, *_ in rows for t in m["tests"]})
    if targets:
        subprocess.run(["cmake", "--build", a.build, "--target", *targets], capture_output=True)

    killed = sum(1 for _, v, *_ in rows if v == "killed")
    unexpected = [m["id"] for m, v, *_ in rows if v == "survived" and "equivalent" not in m]
    summary = f"{killed} of {len(rows)} killed ({100.0 * killed / max(1, len(rows)):.0f} %)"
    if unexpected:
        summary += "; survived without an explanation: " + ", ".join(unexpected)
    print(summary)
    if a.markdown:
        with open(a.markdown, "w", encoding="utf-8") as f:
            f.write("| mutation | kind | file | verdict | by |\n|---|---|---|---|---|\n")
            for m, v, why, _ in rows:
                f.write(f"| `{m['id']}` | {m['kind']} | `{m['file']}` | {v} | {why} |\n")
            f.write(f"\n{summary}\n")
    return 1 if unexpected else 0


if __name__ == "__main__":
    sys.exit(main())
