#!/usr/bin/env python3
"""Success (%) per planner and speed of two sweep files over the worlds both completed in full.

Usage: scripts/plant_compare.py A.jsonl B.jsonl  (e.g. an ode sweep and a gazebo sweep; docs/PLANT.md)
"""
import collections
import json
import sys


def load(path):
    episodes = {}
    for line in open(path):
        d = json.loads(line)
        if d.get("type") == "episode":
            episodes[(d["world"], d["planner"], d["max_speed"])] = d["status"]
    return episodes


def complete_worlds(episodes):
    count = collections.Counter(w for (w, _, _) in episodes)
    most = max(count.values())
    return {w for w, n in count.items() if n == most}


a, b = load(sys.argv[1]), load(sys.argv[2])
worlds = complete_worlds(a) & complete_worlds(b)
planners = sorted({p for (_, p, _) in a}, key=lambda p: ["dwa", "dwa-ddp", "mppi", "mppi-ddp", "log-mppi", "log-mppi-ddp", "ddp"].index(p))
speeds = sorted({s for (_, _, s) in a})
print(f"{len(worlds)} worlds: {','.join(sorted((w.split(':')[1] for w in worlds), key=int))}\n")
print("| planner | " + " | ".join(f"{s} m/s: A / B (collisions A / B)" for s in speeds) + " |")
print("|---|" + "---|" * len(speeds))
for p in planners:
    cells = []
    for s in speeds:
        ra = [a[(w, p, s)] for w in worlds]
        rb = [b[(w, p, s)] for w in worlds]
        pct = lambda r, k: round(100 * sum(x == k for x in r) / len(r))
        cells.append(f"{pct(ra, 'success')} / {pct(rb, 'success')} ({pct(ra, 'collision')} / {pct(rb, 'collision')})")
    print(f"| {p} | " + " | ".join(cells) + " |")
