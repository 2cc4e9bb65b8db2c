#!/usr/bin/env python3
"""Prints docs/benchmarks.md's results table from criterion's estimates (target/criterion).

Usage: cargo bench --bench step && python3 benches/table.py
"""
import json
import os

ROOT = os.path.join(os.path.dirname(__file__), "..", "target", "criterion")


def median_ns(*parts):
    path = os.path.join(ROOT, *parts, "new", "estimates.json")
    try:
        with open(path) as f:
            return json.load(f)["median"]["point_estimate"]
    except OSError:
        return None


def fmt(v, unit=""):
    return "–" if v is None else f"{v:,.0f}{unit}" if v >= 100 else f"{v:.2f}{unit}"


print("| creatures | kernel ns/creature-step | ECS physics ns/creature-step | ECS ÷ kernel "
      "| ECS, one call per step ÷ kernel "
      "| physics, 2 threads speed-up | full step ns/creature-step | full, 2 threads speed-up |")
print("|---|---|---|---|---|---|---|---|")
for n in [100, 1000, 10000, 100000]:
    k = median_ns("physics", "kernel", str(n))
    e1 = median_ns("physics", "ecs_each_step", str(n))
    e = median_ns("physics", "ecs", str(n))
    e2 = median_ns("physics", "ecs_2_threads", str(n))
    f = median_ns("full", "ecs", str(n))
    f2 = median_ns("full", "ecs_2_threads", str(n))
    per = lambda v: None if v is None else v / n
    ratio = lambda a, b: None if a is None or b is None else a / b
    print(f"| {n:,} | {fmt(per(k))} | {fmt(per(e))} | {fmt(ratio(e, k))} | {fmt(ratio(e1, k))} "
          f"| {fmt(ratio(e, e2))} "
          f"| {fmt(per(f))} | {fmt(ratio(f, f2))} |")
la = median_ns("lone_ancestor", "step")
if la is not None:
    print(f"\nlone-ancestor world at step 0: {la / 1000:.1f} µs per step")
