#!/usr/bin/env python3
"""Runs BM_MppiScaling and BM_RolloutYardstick (issue 13) and draws nanoseconds per sample-step
against work (samples x steps, log axis) as an SVG, one line per horizon length, with the
yardstick as a reference mark. Python standard library only.

Usage: scripts/plot_scaling.py [--benchmarks build/ddpnav_benchmarks] [--json FILE] [--out FILE.svg]
With --json FILE an earlier --benchmark_format=json output is read instead of running again.
"""
import argparse
import json
import math
import subprocess
import sys
from collections import defaultdict

COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"]


def run_benchmarks(binary, min_time, repetitions):
    cmd = [binary, "--benchmark_filter=BM_MppiScaling|BM_RolloutYardstick|BM_MppiNav2Size$",
           "--benchmark_format=json", f"--benchmark_min_time={min_time}",
           f"--benchmark_repetitions={repetitions}", "--benchmark_report_aggregates_only=true"]
    print("running:", " ".join(cmd), file=sys.stderr)
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"plot_scaling.py: {binary} failed (status {r.returncode}): {r.stderr.strip()}")
    return json.loads(r.stdout)


def series(data):
    """{steps: [(work, ns per sample-step)]} for the scaling family, the yardstick's (work, ns) and
    BM_MppiNav2Size's ns. Medians over repetitions where the run has them, else single runs."""
    rows = data["benchmarks"]
    if any(b.get("aggregate_name") == "median" for b in rows):
        rows = [b for b in rows if b.get("aggregate_name") == "median"]
    lines, yardstick, nav2 = defaultdict(list), None, None
    for b in rows:
        ns = b["per_sample_step"] * 1e9
        if b["name"].startswith("BM_MppiScaling"):
            lines[int(b["steps"])].append((b["samples"] * b["steps"], ns))
        elif b["name"].startswith("BM_RolloutYardstick"):
            yardstick = (b["samples"] * b["steps"], ns)
        elif b["name"].startswith("BM_MppiNav2Size"):
            nav2 = ns
    return {k: sorted(v) for k, v in sorted(lines.items())}, yardstick, nav2


def svg(lines, yardstick, title):
    w, h, left, right, top, bottom = 720, 440, 70, 150, 40, 55
    pts = [p for v in lines.values() for p in v] + ([yardstick] if yardstick else [])
    x0, x1 = math.floor(math.log10(min(p[0] for p in pts))), math.ceil(math.log10(max(p[0] for p in pts)))
    y1 = max(p[1] for p in pts) * 1.1
    px = lambda x: left + (math.log10(x) - x0) / (x1 - x0) * (w - left - right)
    py = lambda y: h - bottom - y / y1 * (h - top - bottom)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
           f'<text x="{w / 2}" y="20" text-anchor="middle" font-size="14">{title}</text>',
           f'<line x1="{left}" y1="{h - bottom}" x2="{w - right}" y2="{h - bottom}" stroke="black"/>',
           f'<line x1="{left}" y1="{top}" x2="{left}" y2="{h - bottom}" stroke="black"/>']
    for e in range(x0, x1 + 1):
        out.append(f'<line x1="{px(10 ** e):.1f}" y1="{top}" x2="{px(10 ** e):.1f}" y2="{h - bottom}" stroke="#ddd"/>')
        out.append(f'<text x="{px(10 ** e):.1f}" y="{h - bottom + 16}" text-anchor="middle">1e{e}</text>')
    raw = y1 / 5  # about five gridlines, on a 1-2-5 step
    mag = 10 ** math.floor(math.log10(raw))
    step = mag * (1 if raw / mag < 2 else 2 if raw / mag < 5 else 5)
    y = 0.0
    while y <= y1:
        out.append(f'<line x1="{left}" y1="{py(y):.1f}" x2="{w - right}" y2="{py(y):.1f}" stroke="#eee"/>')
        out.append(f'<text x="{left - 6}" y="{py(y) + 4:.1f}" text-anchor="end">{y:g}</text>')
        y += step
    out.append(f'<text x="{(left + w - right) / 2}" y="{h - 15}" text-anchor="middle">work per plan: samples x steps</text>')
    out.append(f'<text x="18" y="{(top + h - bottom) / 2}" text-anchor="middle" '
               f'transform="rotate(-90 18 {(top + h - bottom) / 2})">ns per sample-step</text>')
    for i, (steps, p) in enumerate(lines.items()):
        c = COLORS[i % len(COLORS)]
        out.append('<polyline fill="none" stroke="%s" stroke-width="2" points="%s"/>'
                   % (c, " ".join(f"{px(x):.1f},{py(v):.1f}" for x, v in p)))
        out += [f'<circle cx="{px(x):.1f}" cy="{py(v):.1f}" r="3" fill="{c}"/>' for x, v in p]
        out.append(f'<text x="{w - right + 10}" y="{top + 16 * i + 10}" fill="{c}">MPPI, {steps} steps</text>')
    if yardstick:
        x, v = yardstick
        out.append(f'<rect x="{px(x) - 4:.1f}" y="{py(v) - 4:.1f}" width="8" height="8" fill="black"/>')
        out.append(f'<text x="{w - right + 10}" y="{top + 16 * len(lines) + 10}">&#9632; yardstick (2000x56)</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--benchmarks", default="build/ddpnav_benchmarks")
    ap.add_argument("--json", help="read this benchmark JSON instead of running")
    ap.add_argument("--save-json", help="also write the benchmark JSON here")
    ap.add_argument("--min-time", default="0.2", help="seconds (a plain number: Debian's Google Benchmark takes no unit)")
    ap.add_argument("--repetitions", type=int, default=3, help="the plot uses the median")
    ap.add_argument("--out", default="docs/performance_scaling.svg")
    a = ap.parse_args()
    if a.json:
        with open(a.json) as f:
            data = json.load(f)
    else:
        data = run_benchmarks(a.benchmarks, a.min_time, a.repetitions)
    if a.save_json:
        with open(a.save_json, "w") as f:
            json.dump(data, f, indent=1)
    lines, yardstick, nav2 = series(data)
    if not lines:
        sys.exit("plot_scaling.py: no BM_MppiScaling results in the benchmark output")
    with open(a.out, "w") as f:
        f.write(svg(lines, yardstick, "MPPI plan(): cost per sample-step against work"))
    for steps, p in lines.items():
        print(f"steps {steps}: " + ", ".join(f"{x:g}->{v:.1f} ns" for x, v in p))
    if yardstick:
        print(f"yardstick: {yardstick[1]:.1f} ns per sample-step")
    if yardstick and nav2:
        print(f"BM_MppiNav2Size: {nav2:.1f} ns per sample-step = {nav2 / yardstick[1]:.2f}x the yardstick")


if __name__ == "__main__":
    main()
