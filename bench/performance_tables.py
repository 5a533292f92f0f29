#!/usr/bin/env python3
"""Markdown tables of docs/performance.md from Google Benchmark JSON files (bench/performance.sh).

    performance_tables.py [--commit HASH] [--compile-cost FILE] bench_a.json [bench_b.json ...]

One section per benchmark program, one table per benchmark family (the name up to its first
'/'), one row per benchmark: the CPU and wall time and every user counter the program sets;
the ratios against a baseline (e.g. `ours/slicot`, `eig_over_sweep`) are such counters,
measured in the same run. With repetitions only the mean is shown. The compile-cost table of
bench/compile_cost/compile_cost.sh, if given, is appended as it was printed."""

import argparse
import json
import os
import subprocess

STANDARD = {"name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
            "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit",
            "aggregate_name", "aggregate_unit", "label", "error_occurred", "error_message"}


def fmt(v):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return str(v)
    a = abs(v)
    if v == int(v) and a < 1e9:
        return str(int(v))
    if a >= 100:
        return f"{v:.0f}"
    if a >= 1e-3:
        return f"{v:.3g}"
    return f"{v:.2e}"


def compiler():
    try:
        return subprocess.run(["c++", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        return "unknown compiler"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--commit", default="unknown")
    ap.add_argument("--compile-cost", default="")
    ap.add_argument("files", nargs="*")
    a = ap.parse_args()
    print(f"Commit {a.commit}; {compiler()}.\n")
    for path in a.files:
        doc = json.load(open(path))
        ctx = doc.get("context", {})
        load = ", ".join(f"{x:.1f}" for x in ctx.get("load_avg", []))
        prog = os.path.splitext(os.path.basename(path))[0]
        print(f"### {prog}\n")
        cmd_file = os.path.splitext(path)[0] + ".cmd"
        cmd = open(cmd_file).read().strip() if os.path.isfile(cmd_file) else prog
        print(f"{ctx.get('date', '')}, {ctx.get('num_cpus', '?')} CPUs, load average {load or 'unknown'}, "
              f"library build {ctx.get('library_build_type', '?')}. Command: `{cmd}`.\n")
        families = {}
        for b in doc.get("benchmarks", []):
            if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "mean":
                continue
            fam = b.get("run_name", b["name"]).split("/")[0]
            families.setdefault(fam, []).append(b)
        for fam, rows in families.items():
            counters = []
            for b in rows:
                for k in b:
                    if k not in STANDARD and k not in counters:
                        counters.append(k)
            print("| " + " | ".join(["benchmark", "CPU", "wall"] + [f"`{c}`" for c in counters]) + " |")
            print("|---|---:|---:|" + "---:|" * len(counters))
            for b in rows:
                unit = b.get("time_unit", "ns")
                if b.get("error_occurred"):
                    cells = [f"error: {b.get('error_message', '')}", ""] + [""] * len(counters)
                else:
                    cells = [f"{fmt(b['cpu_time'])} {unit}", f"{fmt(b['real_time'])} {unit}"] + \
                            [fmt(b[c]) if c in b else "" for c in counters]
                name = b.get("run_name", b["name"])
                print("| " + " | ".join([f"`{name}`"] + cells) + " |")
            print()
    if a.compile_cost:
        print("### compile cost (bench/compile_cost/compile_cost.sh --quick --no-demo --no-clang)\n")
        print("```text")
        print(open(a.compile_cost).read().rstrip())
        print("```")


if __name__ == "__main__":
    main()
