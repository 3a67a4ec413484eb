#!/usr/bin/env python3
"""The plot and table of bench_clusters (make bench and make bench-full run it).

    plot_clusters.py CSV [--plot PNG] [--markdown FILE]

Reads bench_clusters' CSV (series, faces, clusters, merge, roots, times, links, memory, balance,
error) and draws, log-log against the input faces, the total time and the solver's memory of each
series with clusters on (solid; dotted without coplanar merging) and off (dashed), with the slopes of the hall with clusters on in the
legend, into --plot (default: clusters_scaling.png beside the CSV). With --markdown, writes the
table of every run in Markdown to that file. Needs matplotlib (Debian's python3-matplotlib).
"""
import argparse
import csv
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SERIES = [("hall", "tab:blue"), ("sphere", "tab:green"), ("cornell", "tab:red")]


def slope(xs, ys):
    """Least-squares slope of log y against log x."""
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    den = sum((a - mx) ** 2 for a in lx)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / den if den > 0 else float("nan")


def number(v):
    """1 234 567 with thin spaces, as the tables of benchmarks/ write them."""
    return f"{int(v):,}".replace(",", " ")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("--plot")
    ap.add_argument("--markdown")
    args = ap.parse_args()
    with open(args.csv, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{args.csv}: no runs")
    for r in rows:
        for k in ("faces", "links", "solver_bytes"):
            r[k] = int(r[k])
        for k in ("total_s", "link_s", "refine_s", "solve_s", "balance_error"):
            r[k] = float(r[k])
        r["error"] = float(r["error"]) if r["error"] not in ("", "nan") else None
        r["clusters"] = r["clusters"] == "1"
        r["merge"] = r.get("merge", "1") == "1"

    fig, (ax_t, ax_m) = plt.subplots(1, 2, figsize=(11, 4.5))
    for name, colour in SERIES:
        for on, merge, style in ((True, True, "-o"), (True, False, ":s"), (False, True, "--x"),
                                 (False, False, "--x")):
            runs = sorted((r for r in rows if r["series"] == name and r["clusters"] == on
                           and r["merge"] == merge), key=lambda r: r["faces"])
            if not runs:
                continue
            xs = [r["faces"] for r in runs]
            label = f"{name}, clusters {'on' if on else 'off'}"
            if not merge:
                label += ", no merge"
            if name == "hall" and on and len(runs) >= 2:
                label += (f" (slopes: time {slope(xs, [r['total_s'] for r in runs]):.2f}, "
                          f"memory {slope(xs, [r['solver_bytes'] for r in runs]):.2f})")
            ax_t.plot(xs, [r["total_s"] for r in runs], style, color=colour, label=label)
            ax_m.plot(xs, [r["solver_bytes"] / 2**20 for r in runs], style, color=colour,
                      label=label)
    for ax, what in ((ax_t, "total time (s)"), (ax_m, "solver memory (MiB)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("input faces")
        ax.set_ylabel(what)
        ax.grid(True, which="both", alpha=0.3)
    ax_t.legend(fontsize=7)
    ax_t.set_title("bench_clusters: time")
    ax_m.set_title("bench_clusters: memory")
    fig.tight_layout()
    plot = args.plot or os.path.join(os.path.dirname(os.path.abspath(args.csv)),
                                     "clusters_scaling.png")
    fig.savefig(plot, dpi=110)
    print(f"saved {plot}")

    if args.markdown:
        lines = ["| series | faces | clusters | merge | roots | total s | link s | refine s | "
                 "solve s | links | links/face | solver MiB | balance | error |",
                 "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            err = f"{100 * r['error']:.2f} %" if r["error"] is not None else ""
            lines.append(
                f"| {r['series']} | {number(r['faces'])} | {'on' if r['clusters'] else 'off'} | "
                f"{'on' if r['merge'] else 'off'} | {number(int(r.get('roots') or 0))} | "
                f"{r['total_s']:.3g} | {r['link_s']:.3g} | {r['refine_s']:.3g} | "
                f"{r['solve_s']:.3g} | {number(r['links'])} | "
                f"{number(round(r['links'] / r['faces']))} | {r['solver_bytes'] / 2**20:.0f} | "
                f"{100 * r['balance_error']:.2f} % | {err} |")
        with open(args.markdown, "w") as f:
            f.write("\n".join(lines) + "\n")
        print(f"saved {args.markdown}")


if __name__ == "__main__":
    main()
