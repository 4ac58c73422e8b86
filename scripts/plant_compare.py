#!/usr/bin/env python3
"""Success and collisions (%) per planner and speed of two sweep files, over the worlds both completed
in full, with the paired view: how many episodes succeed in one file only, and the exact two-sided
McNemar p-value of that split (is the difference more than episode-level chaos?).

Usage: scripts/plant_compare.py A.jsonl B.jsonl  (e.g. an ode sweep and a gazebo sweep; docs/PLANT.md)
"""
import collections
import json
import math
import sys

PLANNER_ORDER = ["dwa", "dwa-ddp", "mppi", "mppi-ddp", "log-mppi", "log-mppi-ddp", "ddp"]


def load(path):
    episodes = {}
    for line in open(path):
        d = json.loads(line)
        if d.get("type") == "episode":
            episodes[(d["world"], d["planner"], d["max_speed"], d.get("trial", 0))] = d["status"]
    return episodes


def complete_worlds(episodes):
    count = collections.Counter(key[0] for key in episodes)
    most = max(count.values())
    return {w for w, n in count.items() if n == most}


def mcnemar_p(a_only, b_only):
    n = a_only + b_only
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(min(a_only, b_only) + 1))
    return min(1.0, 2 * tail / 2**n)


def pairs(a, b, keys):
    return [(a[k], b[k]) for k in keys if k in a and k in b]


def cell(results):
    n = len(results)
    pct = lambda side, status: 100 * sum(r[side] == status for r in results) / n
    a_only = sum(x == "success" and y != "success" for x, y in results)
    b_only = sum(x != "success" and y == "success" for x, y in results)
    return (f"{pct(0, 'success'):.0f} / {pct(1, 'success'):.0f} ({pct(0, 'collision'):.0f} / {pct(1, 'collision'):.0f})",
            f"{a_only} / {b_only}, p {mcnemar_p(a_only, b_only):.2f}")


def main():
    a, b = load(sys.argv[1]), load(sys.argv[2])
    worlds = complete_worlds(a) & complete_worlds(b)
    keys = [k for k in a if k[0] in worlds and k in b]
    planners = sorted({k[1] for k in keys}, key=lambda p: (PLANNER_ORDER + [p]).index(p))
    speeds = sorted({k[2] for k in keys})
    trials = len({k[3] for k in keys})
    print(f"{len(worlds)} worlds x {trials} trial(s): {','.join(sorted((w.split(':')[1] for w in worlds), key=int))}\n")
    header = " | ".join(f"{s} m/s" for s in speeds)
    rows = {p: [cell(pairs(a, b, [k for k in keys if k[1] == p and k[2] == s])) for s in speeds] for p in planners}
    print(f"Success % A / B (collisions % A / B)\n\n| planner | {header} |\n|---|" + "---|" * len(speeds))
    for p in planners:
        print(f"| {p} | " + " | ".join(c[0] for c in rows[p]) + " |")
    pooled = [cell(pairs(a, b, [k for k in keys if k[2] == s])) for s in speeds]
    print("| all planners | " + " | ".join(c[0] for c in pooled) + " |")
    print(f"\nEpisodes that succeed in A only / in B only, exact McNemar p\n\n| planner | {header} |\n|---|" + "---|" * len(speeds))
    for p in planners:
        print(f"| {p} | " + " | ".join(c[1] for c in rows[p]) + " |")
    print("| all planners | " + " | ".join(c[1] for c in pooled) + " |")


if __name__ == "__main__":
    main()
