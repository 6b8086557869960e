#!/usr/bin/env python3
"""Plots per-frame savings against matched area from mcenc --report JSON files, as SVG.

  scripts/plot_savings.py OUT.svg NAME=report.json [NAME=report.json ...]

Each predicted frame is a point: x = matched_area (share of the decoded frame's area rebuilt
from reused patches), y = savings (1 - bytes / per-frame Draco bytes). Standard library only.
"""
import json
import sys

COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"]
W, H, M = 560, 380, 56


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out, series = argv[1], []
    for arg in argv[2:]:
        name, path = arg.split("=", 1)
        frames = json.load(open(path))["frames"]
        pts = [(f["matched_area"], f["savings"]) for f in frames if f["type"] == "predicted"]
        series.append((name, pts))
    x = lambda v: M + v * (W - 2 * M)
    y = lambda v: H - M - (v + 0.2) / 1.2 * (H - 2 * M)  # savings from -0.2 to 1
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" '
           'font-family="sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>']
    for t in range(0, 11, 2):
        v = t / 10
        svg.append(f'<line x1="{x(v)}" y1="{y(-0.2)}" x2="{x(v)}" y2="{y(1)}" stroke="#eee"/>')
        svg.append(f'<text x="{x(v)}" y="{H - M + 16}" text-anchor="middle">{v:.1f}</text>')
    for t in range(-2, 11, 2):
        v = t / 10
        svg.append(f'<line x1="{x(0)}" y1="{y(v)}" x2="{x(1)}" y2="{y(v)}" stroke="#eee"/>')
        svg.append(f'<text x="{M - 6}" y="{y(v) + 4}" text-anchor="end">{v:.1f}</text>')
    svg.append(f'<line x1="{x(0)}" y1="{y(0)}" x2="{x(1)}" y2="{y(1)}" stroke="#999" '
               'stroke-dasharray="4 3"/>')
    svg.append(f'<text x="{W / 2}" y="{H - 14}" text-anchor="middle">matched area (fraction '
               'of the decoded frame)</text>')
    svg.append(f'<text x="14" y="{H / 2}" transform="rotate(-90 14 {H / 2})" '
               'text-anchor="middle">savings vs per-frame Draco</text>')
    for i, (name, pts) in enumerate(series):
        c = COLORS[i % len(COLORS)]
        for a, s in pts:
            svg.append(f'<circle cx="{x(a):.1f}" cy="{y(max(-0.2, s)):.1f}" r="3" fill="{c}"/>')
        svg.append(f'<text x="{M + 10}" y="{M - 30 + 16 * i}" fill="{c}">{name} '
                   f'({len(pts)} predicted frames)</text>')
    svg.append("</svg>")
    open(out, "w").write("\n".join(svg) + "\n")


if __name__ == "__main__":
    main(sys.argv)
