#!/usr/bin/env python3
"""The figures of docs/validation.md that a study's own figures do not draw, from the compacted
studies in docs/validation/ (run with Debian's python3: matplotlib and numpy).

    /usr/bin/python3 scripts/validation_figures.py [docs/validation]

Writes docs/validation/figures/:
  surface_profiles.png  the mean bed surface of the capillary points (analysis/surface_profile),
                        with the thesis' upper fit window and the central window marked
  surface_profiles_dry.png  the same for the dry speeds
  liquid_core.png       the liquid per particle of the bed's core and outer shell over time
                        (analysis/liquid_shells), capillary points and case 7 for 100 s
Points not finished yet are left out.
"""
import csv
import gzip
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def table(path):
    for p in (path, path + ".gz"):
        if os.path.exists(p):
            opener = gzip.open if p.endswith(".gz") else open
            with opener(p, "rt") as f:
                rows = list(csv.reader(l for l in f if not l.startswith("#")))
            head = rows[0]
            data = np.array([[float(v) for v in r] for r in rows[1:] if len(r) == len(head)])
            return {k: data[:, i] for i, k in enumerate(head)}
    return None


def points(root, study):
    d = os.path.join(root, study, "points")
    return sorted(os.listdir(d)) if os.path.isdir(d) else []


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "docs/validation"
    out = os.path.join(root, "figures")
    os.makedirs(out, exist_ok=True)

    for study, name in (("capillary", "surface_profiles.png"),
                        ("dry_speed", "surface_profiles_dry.png")):
        surface_profiles(root, study, os.path.join(out, name))

    liquid_core(root, out)
    print("figures in", out)


def surface_profiles(root, study, path):
    if not points(root, study):
        return
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for p in points(root, study):
        t = table(os.path.join(root, study, "points", p, "analysis", "surface_profile.csv"))
        if t is None:
            continue
        u, v, f = t["u"] * 1e3, t["v"] * 1e3, t["fraction_from_upper"]
        upper = (f >= 0.1) & (f <= 0.6)
        central = (f >= 0.2) & (f <= 0.8)
        ax.plot(u[upper], v[upper], color="0.8", lw=9, solid_capstyle="round", zorder=1)
        ax.plot(u[central], v[central], color="0.55", lw=3, zorder=2)
        ax.plot(u, v, "o-", ms=3, label=p, zorder=3)
    ax.plot([], [], color="0.8", lw=9, label="bins of the thesis' upper window (10-60 %)")
    ax.plot([], [], color="0.55", lw=3, label="bins of the central window (20-80 %)")
    ax.set_xlabel("horizontal position u [mm] (the rising wall on the right)")
    ax.set_ylabel("height of the surface v [mm]")
    ax.set_title("Mean bed surface over the last 6 s (20 bins of each frame's extent)", fontsize=10)
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def liquid_core(root, out):
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for study in ("capillary", "case7_long"):
        for p in points(root, study):
            t = table(os.path.join(root, study, "points", p, "analysis", "liquid_shells.csv"))
            if t is None:
                continue
            line, = ax.plot(t["time"], t["shell_1"], label=f"{p}: core (innermost fifth)")
            ax.plot(t["time"], t["shell_5"], ls="--", color=line.get_color(),
                    label=f"{p}: outer fifth")
    ax.axhline(1.0, color="0.5", lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("liquid per particle / mean [-]")
    ax.set_title("Liquid of the bed's core and outer shell (shells of equal particle count)",
                 fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "liquid_core.png"), dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    main()
