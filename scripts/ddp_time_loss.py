#!/usr/bin/env python3
"""Where a planner's BARN score goes at one speed (docs/DDP.md, "the time lost at 1.0 m/s").

  scripts/ddp_time_loss.py episodes SWEEP.jsonl [--speed 1.0] [--planners ddp,mppi] [--against mppi]
      per planner: the score lost to failures and to successes slower than 2 OT (the harness score
      is OT / clip(AT, 2 OT, 8 OT), so only those lose), and the worlds where the first planner's
      mean score falls furthest below --against's.
  scripts/ddp_time_loss.py traces TRACE.jsonl ...
      per `ddpnav run --trace` file of the DDP system: seconds and mean command per mode, and how
      many recovery stints began.
"""
import argparse
import collections
import json


def episodes(args):
    by = collections.defaultdict(lambda: collections.defaultdict(list))
    with open(args.file) as f:
        for line in f:
            r = json.loads(line)
            if r.get("type") == "episode" and abs(r["max_speed"] - args.speed) < 1e-9:
                by[r["planner"]][r["world"]].append(r)
    for p in args.planners.split(","):
        eps = [e for w in by[p].values() for e in w]
        if not eps:
            continue
        n = len(eps)
        slow = [e for e in eps if e["status"] == "success" and e["score"] < 0.5 - 1e-9]
        far = [e for e in slow if e["time"] > 2.6 * e["optimal_time"]]
        print(f"{p}: {n} episodes, score {sum(e['score'] for e in eps) / n:.4f}; lost to failures "
              f"{sum(0.5 for e in eps if e['status'] != 'success') / n:.4f}, to {len(slow)} successes "
              f"slower than 2 OT {sum(0.5 - e['score'] for e in slow) / n:.4f} (of which {len(far)} "
              f"beyond 2.6 OT: {sum(0.5 - e['score'] for e in far) / n:.4f})")
    first = args.planners.split(",")[0]
    mean = lambda xs: sum(xs) / len(xs)
    rows = []
    for w, a in by[first].items():
        b = by[args.against].get(w)
        if b:
            rows.append((mean([e["score"] for e in a]) - mean([e["score"] for e in b]), w,
                         mean([e["time"] for e in a]), mean([e["time"] for e in b]),
                         mean([e["distance"] for e in a]), mean([e["distance"] for e in b])))
    rows.sort()
    print(f"worlds where {first} scores furthest below {args.against} (score difference, mean time s, mean distance m):")
    for d, w, ta, tb, da, db in rows[: args.top]:
        print(f"  {w}: {d:+.3f}  {ta:.1f} vs {tb:.1f} s  {da:.2f} vs {db:.2f} m")


def traces(args):
    total_s, total_c = collections.Counter(), collections.Counter()
    for path in args.files:
        with open(path) as f:
            rows = [json.loads(line) for line in f]
        seconds, command = collections.Counter(), collections.Counter()
        stints, previous = 0, None
        for r in rows:
            seconds[r["mode"]] += 0.05
            command[r["mode"]] += 0.05 * r["command"][0]
            stints += r["mode"] == "recovery" and previous != "recovery"
            previous = r["mode"]
        parts = [f"{m} {seconds[m]:.1f} s (cmd {command[m] / seconds[m]:.2f})" for m in
                 ("high_speed", "low_speed", "brake", "recovery") if seconds[m] > 0]
        print(f"{path}: {0.05 * len(rows):.1f} s; " + ", ".join(parts) + f"; recovery stints {stints}")
        total_s.update(seconds)
        total_c.update(command)
    n = len(args.files)
    print(f"mean over {n} traces: " + ", ".join(f"{m} {total_s[m] / n:.2f} s (cmd {total_c[m] / total_s[m]:.2f})"
                                               for m in ("high_speed", "low_speed", "brake", "recovery") if total_s[m] > 0))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="what", required=True)
    e = sub.add_parser("episodes")
    e.add_argument("file")
    e.add_argument("--speed", type=float, default=1.0)
    e.add_argument("--planners", default="ddp,mppi")
    e.add_argument("--against", default="mppi")
    e.add_argument("--top", type=int, default=12)
    t = sub.add_parser("traces")
    t.add_argument("files", nargs="+")
    args = ap.parse_args()
    episodes(args) if args.what == "episodes" else traces(args)


if __name__ == "__main__":
    main()
