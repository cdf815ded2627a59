#!/usr/bin/env python3
"""Side-by-side timing of navigation programs, run alternately in one sitting.

Runs each command in turn, round after round (A B C, A B C, ...), so that the
machine's load drifts over all of them alike, and prints for each the median
wall time, the median CPU time (user + sys of the child), the rate in samples
per second when the number of samples (epochs) is given, and the ratio of every
rate to the first command's. The 1-minute load average is printed before and
after, since on a shared machine only ratios measured side by side mean much.

Usage (docs/benchmarks.md, "Side by side"):

    tools/bench-compare/bench_compare.py --rounds 9 \\
        --run 'new=target/release/sinsctl run /tmp/p90 --out /tmp/cmp/new' --samples new=2880000 \\
        --run 'old=./baseline-sinsctl run /tmp/p90 --out /tmp/cmp/old' --samples old=2880000 \\
        --run 'kf-gins=./KF-GINS kf-gins.yaml' --samples kf-gins=720000 \\
        --same /tmp/cmp/new /tmp/cmp/old nav.csv estimates.csv events.csv

A timing measured elsewhere (no binary here) enters with
`--external NAME=SECONDS:SAMPLES`, e.g. `--external kf-gins=15.1:720000`; it is
printed and compared, marked as not measured in this sitting.

`--same DIR_A DIR_B FILE...` compares the named output files of two runs byte
for byte after the timing (exit status 1 if any differs).

Only the Python standard library is used.
"""

from __future__ import annotations

import argparse
import filecmp
import os
import resource
import shlex
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Program:
    name: str
    argv: list[str]
    samples: int | None = None
    wall: list[float] = field(default_factory=list)
    cpu: list[float] = field(default_factory=list)
    external: bool = False


def load_average() -> str:
    try:
        return Path("/proc/loadavg").read_text().split()[0]
    except OSError:
        return f"{os.getloadavg()[0]:.2f}"


def run_once(p: Program, quiet: bool) -> None:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    out = subprocess.DEVNULL if quiet else None
    done = subprocess.run(p.argv, stdout=out, stderr=out, check=False)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"bench_compare: {p.name} failed with status {done.returncode}: {shlex.join(p.argv)}")
    p.wall.append(wall)
    p.cpu.append((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))


def named(value: str, what: str) -> tuple[str, str]:
    name, sep, rest = value.partition("=")
    if not sep or not name or not rest:
        sys.exit(f"bench_compare: {what} must be NAME=..., got {value!r}")
    return name, rest


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", action="append", default=[], metavar="NAME=COMMAND",
                    help="a program to time (shell words); the first is the reference of the ratios")
    ap.add_argument("--samples", action="append", default=[], metavar="NAME=N",
                    help="samples (epochs) the program processes, for the rate")
    ap.add_argument("--external", action="append", default=[], metavar="NAME=SECONDS:SAMPLES",
                    help="a timing measured elsewhere, compared but not run")
    ap.add_argument("--rounds", type=int, default=5, help="alternating rounds (default 5)")
    ap.add_argument("--warmup", type=int, default=1, help="untimed rounds first (default 1: page cache)")
    ap.add_argument("--same", nargs="+", metavar="ARG",
                    help="DIR_A DIR_B FILE...: the files must be byte-identical after the runs")
    ap.add_argument("--verbose", action="store_true", help="show the programs' own output")
    a = ap.parse_args()

    programs: list[Program] = []
    for r in a.run:
        name, cmd = named(r, "--run")
        programs.append(Program(name, shlex.split(cmd)))
    by_name = {p.name: p for p in programs}
    for s in a.samples:
        name, n = named(s, "--samples")
        if name not in by_name:
            sys.exit(f"bench_compare: --samples for unknown program {name!r}")
        by_name[name].samples = int(n)
    for e in a.external:
        name, rest = named(e, "--external")
        secs, _, n = rest.partition(":")
        p = Program(name, [], int(n) if n else None, external=True)
        p.wall = [float(secs)]
        programs.append(p)
    if not any(not p.external for p in programs) and len(programs) < 2:
        sys.exit("bench_compare: give at least two programs (--run / --external)")

    load_before = load_average()
    print(f"load average (1 min) before: {load_before}; cores: {os.cpu_count()}; "
          f"{a.warmup} warm-up + {a.rounds} alternating rounds", flush=True)
    for k in range(a.warmup + a.rounds):
        for p in programs:
            if p.external:
                continue
            run_once(p, not a.verbose)
        if k < a.warmup:
            for p in programs:
                if not p.external:
                    p.wall.clear()
                    p.cpu.clear()
        else:
            line = "  ".join(f"{p.name} {p.wall[-1]:.3f} s" for p in programs if not p.external)
            print(f"round {k - a.warmup + 1}: {line}", flush=True)
    load_after = load_average()

    ref = programs[0]

    def rate(p: Program) -> float | None:
        return p.samples / statistics.median(p.wall) if p.samples else None

    print()
    print(f"| program | median wall [s] | median CPU [s] | samples/s | × {ref.name} (rate) | × {ref.name} (wall) |")
    print("|---|---|---|---|---|---|")
    for p in programs:
        wall = statistics.median(p.wall)
        cpu = f"{statistics.median(p.cpu):.3f}" if p.cpu else "–"
        r = rate(p)
        r_ref = rate(ref)
        ratio_rate = f"{r / r_ref:.2f}" if r and r_ref else "–"
        ratio_wall = f"{statistics.median(ref.wall) / wall:.2f}"
        tag = " (external, not this sitting)" if p.external else ""
        rs = f"{r:,.0f}" if r else "–"
        print(f"| {p.name}{tag} | {wall:.3f} | {cpu} | {rs} | {ratio_rate} | {ratio_wall} |")
    print()
    print(f"load average (1 min) after: {load_after}")
    print("ratios > 1: faster than the reference; rates are per sample, so programs at "
          "different IMU rates compare per sample, not per second of data")

    if a.same:
        if len(a.same) < 3:
            sys.exit("bench_compare: --same needs DIR_A DIR_B and at least one file")
        da, db, files = Path(a.same[0]), Path(a.same[1]), a.same[2:]
        bad = [f for f in files if not filecmp.cmp(da / f, db / f, shallow=False)]
        for f in files:
            print(f"{f}: {'DIFFERS' if f in bad else 'byte-identical'} ({da / f} vs {db / f})")
        if bad:
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
