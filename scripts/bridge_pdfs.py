#!/usr/bin/env python3
"""The bridge-volume PDFs of a study's points side by side, as the thesis' Figures 16-18 and 20
draw them, and the numbers finding 6 of docs/validation.md asks for.

    /usr/bin/python3 scripts/bridge_pdfs.py DIR [--panels AXIS,...] [--lines AXIS]
                                          [--figure OUT.png]

DIR is a study directory (`wetdem study --out DIR`, or its published copy under
docs/validation/); AXIS a column of DIR/study.csv. Each finished point's
analysis/bridge_pdf_log.csv (log bins: the PDF of V_b/V_max) is one line, one panel per value of
the --panels axes (default: one panel), one colour per value of --lines (default: the point);
the figure's first two rows draw analysis/bridge_pdf.csv against V_b in nl on a linear and a
logarithmic axis, as the thesis' Figures 16-18 and 20 do, the third the log bins.
Prints a Markdown table per point: bridges per frame, the fraction at V_max, and for V_max/2,
V_max/4 and V_max/8 the spike ratio: the linear PDF (analysis/bridge_pdf.csv) in the bin holding
that volume over the geometric mean of the four bins around it (2 on each side; the value an
exponentially falling PDF has in the middle) — a bin of bridges that
halved at each rupture (C_D = 0) stands far above 1, a smooth PDF near 1; "-" where the bin
holds fewer than 100 bridges (pooled over the frames, so a few bridges that live long), too few
to tell a spike from noise. Then the mean V_b in nl and the decay volume V_e [nl] of the PDF's exponential tail
(the thesis' Figure 16b: a PDF falling along a straight line on a logarithmic axis): the
least-squares line through ln(PDF) of the linear bins from the PDF's highest bin up to V_max,
the bin holding V_max left out and each bin weighted by its count (Poisson: var ln n = 1/n), over
the bins of 50 bridges or more; R^2 says how straight the tail is. A PDF of one bin (every bridge
at V_max) has no tail: "-".
"""
import argparse
import csv
import gzip
import math
import os
import statistics
import sys


def read_table(path):
    """Rows of a CSV (or its .gz) with `#` comment lines, as dicts of floats."""
    for p in (path, path + ".gz"):
        if os.path.exists(p):
            opener = gzip.open if p.endswith(".gz") else open
            with opener(p, "rt") as f:
                lines = [line for line in f if not line.startswith("#")]
            return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(lines)]
    return None


def spike_ratio(pdf, fraction, least_count=100):
    """The linear PDF in the bin holding `fraction` V_max over the geometric mean of its 4 neighbours;
    nan where that bin holds fewer than `least_count` bridges."""
    at = [i for i, r in enumerate(pdf)
          if r["volume_lo"] <= fraction * pdf[-1]["volume_hi"] < r["volume_hi"]]
    if not at or pdf[at[0]]["count"] < least_count:
        return float("nan")
    i = at[0]
    around = [pdf[j]["density"] for j in (i - 2, i - 1, i + 1, i + 2) if 0 <= j < len(pdf)]
    # the geometric mean: the value at the middle of a PDF that falls exponentially across them
    base = math.exp(statistics.fmean(math.log(d) for d in around)) if around and min(
        around) > 0 else 0.0
    if base > 0:
        return pdf[i]["density"] / base
    return float("inf") if pdf[i]["density"] > 0 else float("nan")  # nan: no bridges near


def exponential_tail(pdf, least_count=50):
    """The decay volume [m^3] and R^2 of a weighted line through ln(density) against V, over the
    bins from the highest one to the one before V_max's (the V_max spike left out)."""
    top = max(range(len(pdf) - 1), key=lambda i: pdf[i]["density"])
    bins = [r for r in pdf[top:-1] if r["count"] >= least_count]
    if len(bins) < 5:
        return None
    w = [r["count"] for r in bins]
    x = [r["volume"] for r in bins]
    y = [math.log(r["density"]) for r in bins]
    sw = sum(w)
    mx = sum(wi * xi for wi, xi in zip(w, x)) / sw
    my = sum(wi * yi for wi, yi in zip(w, y)) / sw
    sxx = sum(wi * (xi - mx) ** 2 for wi, xi in zip(w, x))
    sxy = sum(wi * (xi - mx) * (yi - my) for wi, xi, yi in zip(w, x, y))
    syy = sum(wi * (yi - my) ** 2 for wi, yi in zip(w, y))
    slope = sxy / sxx
    if slope >= 0:
        return None
    return -1.0 / slope, (sxy * sxy / (sxx * syy) if syy > 0 else 1.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("directory")
    ap.add_argument("--panels", default="")
    ap.add_argument("--lines", default="point")
    ap.add_argument("--figure")
    a = ap.parse_args()
    with open(os.path.join(a.directory, "study.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "finished"]
    if not rows:
        sys.exit(f"{a.directory}: no finished point yet")
    panels = [p for p in a.panels.split(",") if p]
    curves = []
    print("| point | bridges per frame | fraction at V_max | spike at V_max/2 | at V_max/4 "
          "| at V_max/8 | mean V_b [nl] | decay volume V_e [nl] | R^2 |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        analysis = os.path.join(a.directory, "points", r["point"], "analysis")
        log_pdf = read_table(os.path.join(analysis, "bridge_pdf_log.csv"))
        lin_pdf = read_table(os.path.join(analysis, "bridge_pdf.csv"))
        if not log_pdf or not lin_pdf:
            print(f"| {r['point']} | (no PDF) | | | | | | | |")
            continue
        spikes = [spike_ratio(lin_pdf, x) for x in (0.5, 0.25, 0.125)]
        tail = exponential_tail(lin_pdf)
        tail_text = f"{tail[0] * 1e12:.0f} | {tail[1]:.3f}" if tail else "– | –"
        print(f"| {r['point']} | {float(r['bridges.bridges_in_pdf_per_frame']):.0f} | "
              f"{float(r['bridges.fraction_at_vmax']):.3f} | "
              + " | ".join("–" if math.isnan(s) else f"{s:.2f}" for s in spikes)
              + f" | {float(r['bridges.mean_volume']) * 1e12:.0f} | {tail_text} |")
        curves.append((tuple(r[p] for p in panels), r[a.lines], log_pdf, lin_pdf))
    if not a.figure:
        return
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    keys = sorted({c[0] for c in curves})

    def as_number(text):
        try:
            return (0, float(text), text)
        except ValueError:
            return (1, 0.0, text)

    # one colour per value of --lines, the same in every panel
    labels = sorted({c[1] for c in curves}, key=as_number)
    colour = {label: f"C{i % 10}" for i, label in enumerate(labels)}
    # the thesis' two rows (Figures 16-18, 20: (a) a linear, (b) a logarithmic vertical axis
    # against V_b in nl), and a third row for the smallest bridges: log bins of V_b/V_max on
    # both axes, each panel on its own scale (C_D = 1's tail reaches 1e-35 V_max)
    fig, axes = plt.subplots(3, len(keys), figsize=(4.2 * len(keys), 9.6), squeeze=False)
    for col, key in enumerate(keys):
        for _, label, log_pdf, lin_pdf in (c for c in curves if c[0] == key):
            # empty bins break the line (no line across a gap), and markers show a PDF of one
            # bin (every bridge at V_max)
            v_nl = [p["volume"] * 1e12 for p in lin_pdf]
            per_nl = [p["density"] * 1e-12 if p["density"] > 0 else float("nan") for p in lin_pdf]
            style = dict(marker="o", markersize=2.5, linewidth=1.2, color=colour[label],
                         label=f"{a.lines} = {label}")
            axes[0][col].plot(v_nl, per_nl, **style)
            axes[1][col].semilogy(v_nl, per_nl, **style)
            x = [p["volume_over_vmax"] for p in log_pdf]
            y = [p["density_vmax"] if p["density_vmax"] > 0 else float("nan") for p in log_pdf]
            axes[2][col].loglog(x, y, **style)
        # the linear axis on the scale of the spread PDFs: a PDF of one bin (every bridge at
        # V_max, beta <= 0.058) stands off its top, as its own row below shows it
        spread = [p["density"] * 1e-12 for c in curves if c[0] == key
                  for p in c[3][:-1] if sum(q["count"] > 0 for q in c[3]) >= 3]
        axes[0][col].set_xlim(0, 1000)
        axes[0][col].set_ylim(0, 1.15 * max(spread) if spread and max(spread) > 0 else None)
        axes[1][col].set_xlim(0, 4000)
        axes[0][col].set_title(", ".join(f"{p} = {v}" for p, v in zip(panels, key)) or a.directory)
        axes[0][col].legend(fontsize=7)
        for row, xlabel in enumerate(["V_b [nl]", "V_b [nl]", "V_b / V_max [-]"]):
            axes[row][col].set_xlabel(xlabel)
            axes[row][col].grid(True, which="major", alpha=0.3)
    axes[0][0].set_ylabel("PDF [1/nl]")
    axes[1][0].set_ylabel("PDF [1/nl]")
    axes[2][0].set_ylabel("PDF of V_b / V_max [-]")
    fig.tight_layout()
    fig.savefig(a.figure, dpi=110)
    print(f"figure: {a.figure}")


if __name__ == "__main__":
    main()
