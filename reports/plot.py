#!/usr/bin/env python3
"""Plots for the quatcheck precision report, and the page that holds them.

Called by `quatcheck report` / `quatcheck merge` on the staged files:

    plot.py --results results.json --tables tables.html --template template.html --out index.html

Reads results.json (schema: docs/report.md), draws every plot with matplotlib
(Debian's python3-matplotlib: a real plotting library that works offline) as
SVG, and writes index.html = template + the C++-rendered tables + the SVGs
inline, so the page needs no network and no other file. Plots:

  * error histograms per op (entry) and subject, over the main classes;
  * error against the rotation angle near 180 deg (from_matrix, to_axis_angle)
    and near 0 (to_axis_angle, slerp, nlerp);
  * error against the distance to gimbal lock (Euler ops, gimbal class);
  * error against the distance from antiparallel (from_two_vectors, look_rotation).

`plan(results)` lists the plots; the browser test uses it to know how many
plots the page must show. Exits non-zero on any failure (the caller then
keeps the previous report).
"""
import argparse
import html
import io
import math
import os
import re
import sys
import tempfile

MAIN_CLASSES = ("uniform", "near_identity", "near_half_turn")

# (op, class, x transform, x label, title)
SCATTER_SPECS = [
    ("from_matrix", "near_half_turn", "pi_minus", "pi - rotation angle (rad)", "near 180 deg"),
    ("to_axis_angle", "near_half_turn", "pi_minus", "pi - rotation angle (rad)", "near 180 deg"),
    ("to_axis_angle", "near_identity", "identity", "rotation angle (rad)", "near 0 deg"),
    ("slerp", "near_parallel", "identity", "angle between q0 and q1 on S^3 (rad)", "near 0 deg"),
    ("nlerp", "near_parallel", "identity", "angle between q0 and q1 on S^3 (rad)", "near 0 deg"),
    ("from_euler", "gimbal", "identity", "distance of the middle angle to gimbal lock (rad)", "near gimbal lock"),
    ("to_euler", "gimbal", "identity", "distance of the middle angle to gimbal lock (rad)", "near gimbal lock"),
    ("euler_to_matrix", "gimbal", "identity", "distance of the middle angle to gimbal lock (rad)", "near gimbal lock"),
    ("from_two_vectors", "near_antiparallel", "identity", "pi - angle(a, b): distance from antiparallel (rad)", "near antiparallel"),
    ("look_rotation", "near_antiparallel", "identity", "pi - angle(f, u): distance from antiparallel (rad)", "near antiparallel"),
]

ZERO_FLOOR = 2.0 ** -12  # where exact (0 ulp) results are drawn on the log axis
CAP = 2.0 ** 20


def num(x):
    if isinstance(x, str):
        return {"inf": math.inf, "-inf": -math.inf, "nan": math.nan}[x]
    return float(x)


def slug(s):
    return re.sub(r"[^A-Za-z0-9]+", "-", s).strip("-").lower()


def entries_in_order(cells):
    seen = []
    for c in cells:
        if c["entry"] not in seen:
            seen.append(c["entry"])
    return seen


def subjects_in_order(results):
    present = {c["subject"] for c in results["cells"]}
    return [s["name"] for s in results["build"]["subjects"] if s["name"] in present]


def plan(results):
    """The plots of this report: list of (id, kind, title, cells)."""
    cells = results["cells"]
    out = []
    for e in entries_in_order(cells):
        cs = [c for c in cells if c["entry"] == e and c["class"] in MAIN_CLASSES and c["accuracy"]["n"] > 0]
        if cs:
            out.append(("hist-" + slug(e), "hist", f"{e}: error histogram over the main classes", cs))
    for op, cls, tr, xlabel, what in SCATTER_SPECS:
        for e in entries_in_order([c for c in cells if c["op"] == op]):
            cs = [c for c in cells if c["entry"] == e and c["class"] == cls and c["points"]]
            if cs:
                out.append((f"scatter-{slug(e)}-{cls}", ("scatter", tr, xlabel), f"{e}: error {what} ({cls})", cs))
    return out


def svg_of(fig, plt):
    buf = io.StringIO()
    fig.savefig(buf, format="svg", bbox_inches="tight", metadata={"Date": None})
    plt.close(fig)
    s = buf.getvalue()
    return s[s.index("<svg"):]


def hist_plot(plt, results, cells, title):
    labels = results["histogram_bins"]
    subjects = [s for s in subjects_in_order(results) if any(c["subject"] == s for c in cells)]
    fig, ax = plt.subplots(figsize=(9, 3.6))
    xs = list(range(len(labels)))
    width = 0.8 / max(1, len(subjects))
    last = 0
    for i, s in enumerate(subjects):
        counts = [0] * len(labels)
        total = 0
        for c in cells:
            if c["subject"] == s:
                for j, v in enumerate(c["accuracy"]["histogram"]):
                    counts[j] += v
                total += c["accuracy"]["n"]
        if total == 0:
            continue
        frac = [v / total for v in counts]
        for j, f in enumerate(frac):
            if f > 0:
                last = max(last, j)
        ax.bar([x - 0.4 + width * (i + 0.5) for x in xs], frac, width=width, label=s)
    ax.set_xticks(xs)
    ax.set_xticklabels(labels, rotation=60, ha="right", fontsize=7)
    ax.set_xlim(-0.6, max(last, 4) + 0.6)
    ax.set_yscale("log")
    ax.set_ylim(1e-6, 1.5)
    ax.set_ylabel("fraction of samples")
    ax.set_xlabel("normwise error (ulps)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(axis="y", alpha=0.3)
    return fig


def scatter_plot(plt, results, cells, title, tr, xlabel):
    subjects = [s for s in subjects_in_order(results) if any(c["subject"] == s for c in cells)]
    series = []
    for s in subjects:
        pts = []
        for c in cells:
            if c["subject"] != s:
                continue
            for _, f, u in c["points"]:
                f, u = num(f), num(u)
                x = math.pi - f if tr == "pi_minus" else f
                if math.isnan(x) or math.isnan(u):
                    continue
                pts.append((x, u))
        series.append((s, pts))
    xpos = [x for _, pts in series for x, _ in pts if x > 0]
    # x = 0 (exactly at the singular point, or a half turn within rounding) sits
    # at a floor a decade left of the smallest positive x.
    xfloor = min(xpos) / 10 if xpos else 1e-12
    fig, ax = plt.subplots(figsize=(9, 4))
    markers = "o^sDv<>xP*"
    any_zero = False
    for i, (s, pts) in enumerate(series):
        xs = [max(x, xfloor) for x, u in pts if u <= CAP]
        ys = [max(u, ZERO_FLOOR) for x, u in pts if u <= CAP]
        big = [max(x, xfloor) for x, u in pts if u > CAP]
        any_zero = any_zero or any(x <= 0 for x, _ in pts)
        ax.scatter(xs, ys, s=9, alpha=0.6, marker=markers[i % len(markers)], label=s)
        if big:
            ax.scatter(big, [CAP * 2] * len(big), s=18, marker="^", color="red", label=f"{s}: > 2^20 ulps (wrong answer)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.axhline(0.5, color="grey", lw=0.6, ls="--")
    ax.axhline(1.0, color="grey", lw=0.6, ls=":")
    if any_zero:
        ax.axvline(xfloor * 1.8, color="grey", lw=0.5)
        xlabel += f"; x = 0 drawn at {xfloor:.1e}"
    ax.set_xlabel(xlabel)
    ax.set_ylabel("normwise error (ulps; 0 drawn at 2^-12)")
    ax.set_title(title, fontsize=10)
    if any(pts for _, pts in series):
        ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    return fig


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", required=True)
    ap.add_argument("--tables", required=True)
    ap.add_argument("--template", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)

    os.environ.setdefault("MPLCONFIGDIR", tempfile.mkdtemp(prefix="qc-mpl-"))
    import json

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    matplotlib.rcParams["svg.hashsalt"] = "quatcheck"
    matplotlib.rcParams["svg.fonttype"] = "none"
    matplotlib.rcParams["font.family"] = "DejaVu Sans"

    with open(a.results) as f:
        results = json.load(f)
    with open(a.tables) as f:
        tables = f.read()
    with open(a.template) as f:
        template = f.read()

    figures = []
    nav = []
    for pid, kind, title, cells in plan(results):
        if kind == "hist":
            fig = hist_plot(plt, results, cells, title)
        else:
            _, tr, xlabel = kind
            fig = scatter_plot(plt, results, cells, title, tr, xlabel)
        svg = svg_of(fig, plt)
        figures.append(
            f'<figure class="plot" id="{pid}" data-plot="{pid}">\n{svg}\n<figcaption>{html.escape(title)}</figcaption>\n</figure>'
        )
        nav.append(pid)

    opts = results["options"]
    page = (
        template.replace("{{TITLE}}", "quatcheck precision report")
        .replace("{{SUBTITLE}}", html.escape(
            f"seed {opts['seed']}; {opts['samples_main_classes']} samples per cell in the main classes, "
            f"{opts['samples_other_classes']} in the others; {results['totals']['cells']} cells, "
            f"{results['totals']['samples']} samples"))
        .replace("{{PLOT_COUNT}}", str(len(figures)))
        .replace("{{TABLES}}", tables)
        .replace("{{PLOTS}}", "\n".join(figures))
    )
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        f.write(page)
    os.replace(tmp, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
