#!/usr/bin/env python3
"""The figures of docs/scenes.md from the runs' analysis, and a copy of what they are drawn from.

    /usr/bin/python3 scripts/scene_figures.py RUNS_DIR [DOCS_DIR]

RUNS_DIR holds run directories named chute_<dry|wet>_<angle>deg, silo_<dry|wet>_D<n>d and
heap_<dry|wet> (as
`wetdem run cases/chute/... --out RUNS_DIR/...` makes them, analyzed). Each one's summary.json
and the tables the figures need (analysis/depth_profile.csv, layer_flow.csv, discharge.csv,
heap.csv) are
copied to DOCS_DIR/<run>/ (default docs/scenes), and DOCS_DIR gets:
  chute_profiles.png   velocity, solid fraction, temperature and coordination number against
                       the height, per angle
  chute_flow.png       depth-averaged velocity against time, per angle
  silo_discharge.png   mean mass flow rate against the orifice size, with Beverloo's law
  heap_angle.png       the heap's angle and height against time, per run
Needs Debian's python3-matplotlib and python3-numpy.
"""
import json
import os
import re
import shutil
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wetdem_figures import read_table  # noqa: E402  (the run figures' table reader)


def collect(runs, docs):
    found = {}
    for name in sorted(os.listdir(runs)):
        src = os.path.join(runs, name)
        if not os.path.exists(os.path.join(src, "summary.json")):
            continue
        if not re.match(r"(chute|silo|heap)_", name):
            continue
        dst = os.path.join(docs, name)
        os.makedirs(dst, exist_ok=True)
        shutil.copy(os.path.join(src, "summary.json"), dst)
        for t in ("depth_profile.csv", "layer_flow.csv", "discharge.csv", "heap.csv"):
            p = os.path.join(src, "analysis", t)
            if os.path.exists(p):
                shutil.copy(p, dst)
        found[name] = dst
    return found


def main(runs, docs):
    os.makedirs(docs, exist_ok=True)
    found = collect(runs, docs)
    chutes = sorted((n for n in found if n.startswith("chute_")),
                    key=lambda n: (n.split("_")[1], int(re.search(r"(\d+)deg", n).group(1))))
    if chutes:
        cols = ("velocity_x", "solid_fraction", "temperature", "coordination_number")
        fig, axs = plt.subplots(1, 4, figsize=(13, 4.2), sharey=True)
        for n in chutes:
            d = read_table(os.path.join(found[n], "depth_profile.csv"))
            ls = "-" if "_dry_" in n else "--"
            label = n.replace("chute_", "").replace("deg", "°").replace("_", " ")
            for ax, col in zip(axs, cols):
                if col in d:
                    ax.plot(d[col], d["y_over_d"], ls, lw=1.3, label=label)
        for ax, lab in zip(axs, ("velocity $u_x$ [m/s]", "solid fraction",
                                 "granular temperature [m$^2$/s$^2$]", "coordination number")):
            ax.set_xlabel(lab)
            ax.grid(alpha=0.3)
        axs[0].set_ylabel("height above the base / d")
        axs[0].legend(fontsize=8)
        fig.suptitle("Chute: depth profiles over the last 0.5 s (coarse-grained across x and z)",
                     fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(docs, "chute_profiles.png"), dpi=120)
        plt.close(fig)
        fig, ax = plt.subplots(figsize=(7, 3.8))
        for n in chutes:
            q = read_table(os.path.join(found[n], "layer_flow.csv"))
            ls = "-" if "_dry_" in n else "--"
            ax.plot(q["time"], q["depth_averaged_velocity"], ls, lw=1.1,
                    label=n.replace("chute_", "").replace("deg", "°").replace("_", " "))
        ax.set_xlabel("time [s]")
        ax.set_ylabel("depth-averaged velocity [m/s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(docs, "chute_flow.png"), dpi=120)
        plt.close(fig)
    silos = [n for n in found if n.startswith("silo_")]
    if silos:
        fig, ax = plt.subplots(figsize=(6, 4))
        d = 2.5e-3
        for kind, marker in (("dry", "o"), ("wet", "s")):
            pts = []
            for n in silos:
                if f"_{kind}_" not in n:
                    continue
                s = json.load(open(os.path.join(found[n], "summary.json")))
                dis = s.get("discharge", {})
                do = int(re.search(r"D(\d+)d", n).group(1)) * d
                if dis.get("mass_flow_rate") is not None:
                    pts.append((do, dis["mass_flow_rate"], dis.get("mass_flow_rate_std") or 0))
            if pts:
                pts.sort()
                x, y, e = map(np.array, zip(*pts))
                ax.errorbar(x / d, y * 1e3, yerr=e * 1e3, fmt=marker, capsize=3, label=kind)
        x = np.linspace(4, 10, 50) * d
        rho_b = 0.6 * 2500.0
        w = 0.58 * rho_b * np.sqrt(9.81) * np.clip(x - 1.5 * d, 0, None) ** 2.5
        ax.plot(x / d, w * 1e3, "k-", lw=1, label="Beverloo, C = 0.58, k = 1.5, $\\rho_b$ = 1500")
        ax.set_xlabel("orifice diameter $D_o$ / d")
        ax.set_ylabel("mass flow rate [g/s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(docs, "silo_discharge.png"), dpi=120)
        plt.close(fig)
    heaps = sorted(n for n in found if n.startswith("heap_"))
    if heaps:
        fig, axs = plt.subplots(1, 2, figsize=(10, 3.8))
        for n in heaps:
            h = read_table(os.path.join(found[n], "heap.csv"))
            label = n.replace("heap_", "").replace("_", " ")
            axs[0].plot(h["time"], h["angle"], lw=1.1, label=label)
            axs[1].plot(h["time"], h["height"] * 1e3, lw=1.1, label=label)
        axs[0].set_ylabel("heap angle [deg]")
        axs[1].set_ylabel("heap height [mm]")
        for ax in axs:
            ax.set_xlabel("time [s]")
            ax.grid(alpha=0.3)
        axs[0].legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(docs, "heap_angle.png"), dpi=120)
        plt.close(fig)
    print("figures in", docs)


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2] if len(sys.argv) == 3 else "docs/scenes")
