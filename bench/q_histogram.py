#!/usr/bin/env python3
"""Histogram of the best Q per object from an mpeg7_validate CSV, as an SVG (docs/method.md).

  build/release/bench/mpeg7_validate --every 7 --csv /tmp/mpeg7.csv --sheet ''
  bench/q_histogram.py /tmp/mpeg7.csv docs/figures/q_histogram.svg "MPEG-7, every 7th silhouette"
"""

import csv
import sys


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    source, target = sys.argv[1], sys.argv[2]
    title = sys.argv[3] if len(sys.argv) > 3 else source
    with open(source, newline="") as f:
        q = sorted(float(row["q"]) for row in csv.DictReader(f))
    if not q:
        print(f"q_histogram: no rows in {source}", file=sys.stderr)
        return 1
    bins = [0] * 20  # 0.05 wide
    for v in q:
        bins[min(19, int(v / 0.05))] += 1
    median = q[len(q) // 2] if len(q) % 2 else 0.5 * (q[len(q) // 2 - 1] + q[len(q) // 2])
    high = sum(v >= 0.95 for v in q)
    w, h, left, bottom, top = 640, 320, 50, 40, 40
    plot_w, plot_h = w - left - 20, h - bottom - top
    peak = max(bins)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="DejaVu Sans, sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<text x="{left}" y="20" font-size="14">{title}: best Q of {len(q)} objects</text>']
    # the paper's optimal range 0.66-0.76
    x0, x1 = left + plot_w * 0.66, left + plot_w * 0.76
    out.append(f'<rect x="{x0:.1f}" y="{top}" width="{x1 - x0:.1f}" height="{plot_h}" fill="#e8f2e8"/>')
    for k, n in enumerate(bins):
        bh = plot_h * n / peak
        x = left + plot_w * k / 20
        out.append(f'<rect x="{x + 1:.1f}" y="{top + plot_h - bh:.1f}" width="{plot_w / 20 - 2:.1f}" '
                   f'height="{bh:.1f}" fill="#4a78b0"><title>{k * 0.05:.2f}-{(k + 1) * 0.05:.2f}: {n}</title></rect>')
    xm = left + plot_w * median
    out.append(f'<line x1="{xm:.1f}" x2="{xm:.1f}" y1="{top}" y2="{top + plot_h}" stroke="#c0392b" stroke-dasharray="4 3"/>')
    out.append(f'<text x="{xm + 4:.1f}" y="{top + 12}" fill="#c0392b">median {median:.3f}</text>')
    out.append(f'<line x1="{left}" x2="{left + plot_w}" y1="{top + plot_h}" y2="{top + plot_h}" stroke="black"/>')
    for k in range(0, 11):
        x = left + plot_w * k / 10
        out.append(f'<text x="{x:.1f}" y="{top + plot_h + 16}" text-anchor="middle">{k / 10:.1f}</text>')
    out.append(f'<text x="{left}" y="{h - 6}">Q (bins of 0.05); green: the paper\'s optimal range 0.66-0.76; '
               f'{high} of {len(q)} at or above 0.95</text>')
    out.append('</svg>')
    with open(target, "w") as f:
        f.write("\n".join(out) + "\n")
    print(f"q_histogram: {len(q)} objects, median {median:.3f}, >= 0.95: {high}; wrote {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
