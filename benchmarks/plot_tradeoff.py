#!/usr/bin/env python3
"""Plots and tables of bench_tradeoff and bench_kernels (make bench runs it).

    plot_tradeoff.py RESULTS_DIR [--plots DIR] [--markdown FILE] [--command TEXT]

Reads RESULTS_DIR/tradeoff.csv, tradeoff_targets.csv, scaling.csv and kernels.json (bench_kernels'
Google Benchmark output, when there),
draws error against time (log-log, one curve per method, per scene) and links against leaves,
into --plots (default RESULTS_DIR), and writes a Markdown report (--markdown, default
RESULTS_DIR/RESULTS.md) with the machine, the command and every table. Needs matplotlib
(Debian's python3-matplotlib).
"""
import argparse
import csv
import datetime
import json
import math
import os
import platform

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

METHODS = [("hierarchical", "tab:blue"), ("hierarchical-f", "tab:cyan"),
           ("hierarchical-constant", "tab:purple"), ("hierarchical-quadratic", "tab:olive"),
           ("hierarchical-dm-contact", "tab:brown"), ("hierarchical-dm", "tab:pink"),
           ("classic", "tab:red"),
           ("progressive", "tab:green")]

# RenderPark (its C++ port: Galerkin radiosity, a linear basis per element, shaft culling,
# clustering, lazy linking; one thread), as measured on the same scenes, cameras and picture
# metric (128-pixel-wide render, luminance in 2 x 2 blocks against a path-traced reference,
# emitters and the pixels beside them left out) and reported to the project beside the accuracy
# targets: (threshold, seconds, error).
RENDERPARK = {
    "cornell": [(1e-4, 0.04, 0.0345), (1e-5, 0.18, 0.0194), (1e-6, 0.99, 0.0155),
                (1e-8, 27.6, 0.0137)],
    "furnished_room": [(1e-5, 0.68, 0.026), (1e-6, 2.35, 0.0097), (1e-7, 9.9, 0.0055)],
}
# The targets of the picture metric (scene: (error, at most seconds)).
PICTURE_TARGETS = {
    "cornell": [(0.02, 0.25), (0.01, 2.0), (0.007, None)],
    "furnished_room": [(0.025, 0.4), (0.01, 1.5), (0.005, 6.0)],
}


def read(path):
    """A CSV's rows; lines before its header (Google Benchmark writes its context there) skipped."""
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        lines = f.read().splitlines()
    start = next((i for i, l in enumerate(lines) if l.startswith(("name,", "scene,"))), 0)
    return list(csv.DictReader(lines[start:]))


def num(row, key):
    return float(row[key])


def pareto(points):
    """The points (time, error) not beaten in both by another, sorted by time."""
    front, best = [], math.inf
    for t, e in sorted(points):
        if e < best:
            front.append((t, e))
            best = e
    return front


def machine():
    model = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} hardware threads, {platform.system()} {platform.release()}"


def has(rows, key):
    return bool(rows) and key in rows[0] and rows[0][key] not in (None, "")


def plot_tradeoff(rows, scene, out):
    """Two panels: the picture's error in 2 x 2 blocks (the smooth display; RenderPark's figures
    beside it), and the error at surface points."""
    picture = has(rows, "blocks_rmse_corrected")
    fig, axes = plt.subplots(1, 2 if picture else 1, figsize=(13 if picture else 7, 5),
                             squeeze=False)
    panels = [("l2_lum_corrected", "noise_l2_lum", "surface points: luminance relative L2 error")]
    if picture:
        panels.insert(0, ("blocks_rmse_corrected", "blocks_noise",
                          "picture, 2 x 2 blocks: luminance relative RMS error"))
    for ax, (key, noise_key, title) in zip(axes[0], panels):
        for method, colour in METHODS:
            pts = [(num(r, "time_s"), max(num(r, key), 1e-4)) for r in rows
                   if r["scene"] == scene and r["method"] == method]
            if not pts:
                continue
            ax.scatter(*zip(*pts), s=14, color=colour, alpha=0.45)
            front = pareto(pts)
            ax.plot(*zip(*front), "-o", color=colour, ms=4, label=f"{method} (best at each time)")
        if key == "blocks_rmse_corrected" and scene in RENDERPARK:
            t = [x[1] for x in RENDERPARK[scene]]
            e = [x[2] for x in RENDERPARK[scene]]
            ax.plot(t, e, "-s", color="black", ms=5, label="RenderPark (one thread)")
            for target, seconds in PICTURE_TARGETS.get(scene, []):
                if seconds:
                    ax.plot([seconds], [target], marker="*", color="tab:orange", ms=11, ls="none")
            ax.plot([], [], marker="*", color="tab:orange", ms=11, ls="none",
                    label="targets (error, time)")
        noise = next((num(r, noise_key) for r in rows if r["scene"] == scene), None)
        for target in (0.05, 0.02, 0.01):
            ax.axhline(target, color="grey", lw=0.6, ls=":")
            ax.text(0.01, target * 1.04, f"{target:.0%}", color="grey", fontsize=8,
                    transform=ax.get_yaxis_transform())
        if noise:
            ax.axhline(noise, color="black", lw=0.8, ls="--",
                       label=f"reference noise floor ({noise:.2%})")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("time to solve, s (hrad: all cores)")
        ax.set_ylabel("error (the reference's noise removed)")
        ax.set_title(f"{scene}: {title}", fontsize=10)
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def least_time(rows, scene, method, key, target):
    """The least time of a row of `method` on `scene` with `key` at most `target`, or 0."""
    ts = [num(r, "time_s") for r in rows if r["scene"] == scene and r["method"] == method and
          num(r, key) <= target]
    return min(ts) if ts else 0.0


def plot_scaling(rows, out):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    markers = {"cornell": "o", "furnished_room": "s", "open_yard": "^"}
    for method, colour in [m for m in METHODS if m[0] in ("hierarchical", "hierarchical-f", "classic")]:
        for scene, m in markers.items():
            pts = [(num(r, "leaves"), num(r, "links"), num(r, "time_s")) for r in rows
                   if r["scene"] == scene and r["method"] == method]
            if not pts:
                continue
            n, links, t = zip(*pts)
            axes[0].scatter(n, links, marker=m, color=colour, s=16, label=f"{method}, {scene}")
            axes[1].scatter(n, t, marker=m, color=colour, s=16, label=f"{method}, {scene}")
    for ax, what in zip(axes, ("links (stored form factors)", "time, s")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("leaves (elements)")
        ax.set_ylabel(what)
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
    axes[0].legend(fontsize=7)
    axes[0].set_title("links against leaves")
    axes[1].set_title("time against leaves")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def fmt_time(s):
    s = float(s)
    return "–" if s <= 0 else (f"{s:.3f} s" if s < 10 else f"{s:.1f} s")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("results")
    ap.add_argument("--plots")
    ap.add_argument("--markdown")
    ap.add_argument("--command", default="make bench")
    a = ap.parse_args()
    plots = a.plots or a.results
    md_path = a.markdown or os.path.join(a.results, "RESULTS.md")
    os.makedirs(plots, exist_ok=True)
    rel = os.path.relpath(plots, os.path.dirname(os.path.abspath(md_path)))

    rows = read(os.path.join(a.results, "tradeoff.csv"))
    targets = read(os.path.join(a.results, "tradeoff_targets.csv"))
    scaling = read(os.path.join(a.results, "scaling.csv"))
    kernels = []
    kpath = os.path.join(a.results, "kernels.json")
    if os.path.exists(kpath):
        with open(kpath) as f:
            kernels = json.load(f).get("benchmarks", [])
    scenes = list(dict.fromkeys(r["scene"] for r in rows))

    for s in scenes:
        plot_tradeoff(rows, s, os.path.join(plots, f"tradeoff_{s}.png"))
    if rows:
        plot_scaling(rows, os.path.join(plots, "scaling.png"))

    md = []
    md.append("# hrad benchmarks: the speed/accuracy trade\n")
    md.append(f"Made by `{a.command}` on {datetime.date.today().isoformat()}, on {machine()}. "
              "Times are wall-clock on all cores of that machine (a shared machine: ±15 %). "
              "Errors are against the Monte Carlo reference of `hrad/embree/path_reference.hpp` "
              "at area-stratified points on the surfaces that do not emit, with the reference's "
              "own noise removed in quadrature (its noise floor is in each table).\n")
    md.append("## Time to reach an error (luminance relative L2)\n")
    md.append("| scene | target | hierarchical (faster oracle) | classic gathering | progressive | hierarchical's speed-up over classic |")
    md.append("|---|---|---|---|---|---|")
    for t in targets:
        sp = float(t["speedup_vs_classic"])
        md.append(f"| {t['scene']} | {float(t['target']):.0%} | {fmt_time(t['hierarchical_s'])} | "
                  f"{fmt_time(t['classic_s'])} | {fmt_time(t['progressive_s'])} | "
                  f"{'%.0f×' % sp if sp > 0 else '–'} |")
    md.append("\n'–': not reached by any configuration of the grid.\n")
    if has(rows, "blocks_rmse_corrected"):
        md.append("## Time to reach a picture error (2 × 2 blocks, the smooth display)\n")
        md.append("The picture of the scene camera, 128 pixels wide, against the reference's "
                  "picture of the same pixel centres: luminance averaged in 2 × 2 blocks, a block "
                  "left out when one of its pixels shows an emitter, touches one or sees nothing; "
                  "the reference's noise removed in quadrature. RenderPark's figures (one thread) "
                  "were measured with the same metric on the same scenes.\n")
        md.append("| scene | target error | target time | hierarchical | RenderPark | met |")
        md.append("|---|---|---|---|---|---|")
        for s in scenes:
            for target, seconds in PICTURE_TARGETS.get(s, []):
                t = least_time(rows, s, "hierarchical", "blocks_rmse_corrected", target)
                rp = [x[1] for x in RENDERPARK.get(s, []) if x[2] <= target]
                met = t > 0 and (seconds is None or t <= seconds)
                md.append(f"| {s} | {target:.1%} | {fmt_time(seconds or 0)} | {fmt_time(t)} | "
                          f"{fmt_time(min(rp)) if rp else '–'} | {'yes' if met else 'no'} |")
        md.append("")
    for s in scenes:
        md.append(f"## {s}\n")
        md.append(f"![error against time]({rel}/tradeoff_{s}.png)\n")
        md.append("| method | ε | min area | N | hemicube | shots | time | peak MB | leaves | links | bytes/link | L2 | L2 (constant) | L∞ | picture, pixels | picture, 2 × 2 | 2 × 2 (constant) | bias | balance |")
        md.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in rows:
            if r["scene"] != s:
                continue
            hier = r["method"].startswith("hierarchical")
            md.append(
                f"| {r['method']} | {r['eps'] if hier else ''} | {r['min_area'] if hier else ''} | "
                f"{r['elements'] if not hier else ''} | {r['hemicube'] if not hier else ''} | "
                f"{r['shots'] if r['method'] == 'progressive' else ''} | {fmt_time(r['time_s'])} | "
                f"{float(r['peak_mb']):.0f} | {r['leaves']} | {r['links']} | "
                f"{r['bytes_per_link']} | "
                f"{float(r['l2_lum_corrected']):.2%} | {float(r['l2_lum_constant']):.2%} | "
                f"{float(r['linf_lum']):.1%} | {float(r['image_rmse_corrected']):.2%} | "
                f"{float(r.get('blocks_rmse_corrected') or 0):.2%} | "
                f"{float(r.get('blocks_rmse_constant_corrected') or 0):.2%} | "
                f"{float(r.get('blocks_bias') or 0):+.2%} | "
                f"{float(r['balance_error']):.0e} |")
        noise = next((float(r["noise_l2_lum"]) for r in rows if r["scene"] == s), 0.0)
        md.append(f"\nReference noise floor (luminance L2): {noise:.2%}.\n")
    md.append("## Scaling\n")
    md.append(f"![links and time against leaves]({rel}/scaling.png)\n")
    md.append("| scene | method | log-log slope of links | of time |")
    md.append("|---|---|---|---|")
    by = {}
    for r in scaling:
        by.setdefault((r["scene"], r["method"]), {})[r["fit"]] = float(r["slope"])
    for (scene, method), v in by.items():
        md.append(f"| {scene} | {method} | {v.get('links', 0):.2f} | {v.get('time', 0):.2f} |")
    md.append("")
    if kernels:
        md.append("## Kernels (one thread, Google Benchmark)\n")
        md.append("| kernel | time per call | counters |")
        md.append("|---|---|---|")
        for k in kernels:
            extra = ", ".join(f"{c} {k[c]:.4g}" for c in ("elements", "links", "rays/s") if k.get(c))
            md.append(f"| {k['name']} | {float(k['real_time']):.3g} {k['time_unit']} | {extra} |")
        md.append("")
    with open(md_path, "w") as f:
        f.write("\n".join(md) + "\n")
    print(f"wrote {md_path} and the plots in {plots}")


if __name__ == "__main__":
    main()
