"""Two builds of libsimpnet_core side by side on one Google Benchmark binary: rounds alternate
between the libraries (LD_LIBRARY_PATH overrides the binary's RUNPATH), so a speed change is a
ratio measured in one run on one machine, not two figures from different days.

    cp -a build/dev/cpp/libsimpnet_core.so* /tmp/before/     # before the change
    ... rebuild ...
    python bench/ab_builds.py build/dev/bench/bench_spheres /tmp/before build/dev/cpp --rounds 6

Per benchmark: the fastest and the median CPU time of each build over the rounds, and the ratio
of the fastest (before / after; > 1: the change is faster). --out writes them as JSON.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import statistics
import subprocess
import sys


def run_round(binary: str, lib_dir: str, benchmark_filter: str, min_time: float) -> dict[str, float]:
    out = subprocess.run([binary, f"--benchmark_min_time={min_time}", f"--benchmark_filter={benchmark_filter}",
                          "--benchmark_format=json"], env={**os.environ, "LD_LIBRARY_PATH": lib_dir},
                         capture_output=True, text=True, check=True).stdout
    return {b["name"]: float(b["cpu_time"]) for b in json.loads(out)["benchmarks"]}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("binary", help="a Google Benchmark executable linked against libsimpnet_core")
    parser.add_argument("before", help="folder holding the first build's libsimpnet_core.so*")
    parser.add_argument("after", help="folder holding the second build's libsimpnet_core.so*")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--filter", default=".", help="--benchmark_filter")
    parser.add_argument("--min-time", type=float, default=0.2, help="--benchmark_min_time (s)")
    parser.add_argument("--out", help="JSON file for the figures")
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error(f"--rounds: expected >= 1, got {args.rounds}")
    for folder in (args.before, args.after):
        if not any(name.startswith("libsimpnet_core.so") for name in os.listdir(folder)):
            parser.error(f"{folder}: expected a folder with libsimpnet_core.so*")
    times: dict[str, dict[str, list[float]]] = collections.defaultdict(lambda: {"before": [], "after": []})
    for _ in range(args.rounds):
        for tag in ("before", "after"):
            for name, t in run_round(args.binary, getattr(args, tag), args.filter, args.min_time).items():
                times[name][tag].append(t)
    report = {}
    for name, t in times.items():
        row = {f"{tag}_{stat}": f(t[tag]) for tag in ("before", "after")
               for stat, f in (("min", min), ("median", statistics.median))}
        row["ratio_of_min"] = row["before_min"] / row["after_min"]
        report[name] = row
        print(f"{name:42s} before {row['before_min']:10.3f} (median {row['before_median']:10.3f})  "
              f"after {row['after_min']:10.3f} (median {row['after_median']:10.3f})  x{row['ratio_of_min']:.2f}")
    if args.out:
        with open(args.out, "w") as f:
            json.dump({"binary": args.binary, "rounds": args.rounds, "benchmarks": report}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
