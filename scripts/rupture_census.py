#!/usr/bin/python3
"""Where the liquid bridges rupture, counted two ways on the same run (docs/validation.md,
finding 10):

  counted  the engine's per-particle rupture counts (frames of version 3 and 4): every rupture
           of a bridge with liquid between two particles, however short the bridge lived;
  released the same ruptures weighted by the liquid they released (the engine's per-particle
           sums of V_b/2): where the liquid is redistributed;
  seen     the bridges of one frame gone in the next (what frames without counts allow): only
           the bridges that lasted past a frame.

For the frames from T_FROM on, it prints per run: the ruptures (or liquid) per second; their mean
distance from the bed's centre over the bed's rms radius; the liquid per particle of the
particles taking part, each weighted by its ruptures (or released liquid), over the mean of all (below 1: bridges
rupture where the bed is drier than its mean); and the share of the ruptures in the innermost
and outermost fifth of the bed (by distance to its centre).

  /usr/bin/python3 scripts/rupture_census.py RUN_DIR [RUN_DIR ...] [--from T_FROM]
                                             [--figure OUT.png]

With --figure it also draws, one row per run, the maps of its analysis/maps.csv side by side:
the liquid per particle, the rupture rate and the rate at which ruptures release liquid.

Reads the frames with the Python module of the build in build/ (build/python).
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build",
                                "python"))
import wetdem  # noqa: E402


def census(run_dir, t_from):
    frames = wetdem.open(run_dir).frames
    times = frames.times
    first = int(np.searchsorted(times, t_from - 1e-9))
    if first < 1:
        first = 1
    names = ("counted", "released", "seen")
    totals, dist, liquid, core, outer = ({n: 0.0 for n in names} for _ in range(5))
    seconds = 0.0
    prev = frames[first - 1]
    if prev.ruptures is None:
        raise SystemExit(f"{run_dir}: its frames hold no rupture counts (written before them)")
    for k in range(first, len(frames)):
        cur = frames[k]
        seconds += cur.time - prev.time
        xy = prev.position[:, :2]
        centre = xy.mean(axis=0)
        d = np.hypot(*(xy - centre).T)
        rms = np.sqrt((d * d).mean())
        rank = np.empty(len(d), dtype=int)
        rank[np.argsort(d)] = np.arange(len(d))
        fifth = len(d) // 5
        mean_liquid = prev.liquid.mean()
        # the weight of every particle of `prev` in each count (particles of both frames)
        same = np.intersect1d(prev.id, cur.id, assume_unique=True)
        ia = np.searchsorted(prev.id, same)
        ib = np.searchsorted(cur.id, same)
        counted = np.zeros(len(prev.id))
        rise = cur.ruptures[ib].astype(np.int64) - prev.ruptures[ia].astype(np.int64)
        counted[ia] = 0.5 * np.maximum(rise, 0)
        released = np.zeros(len(prev.id))
        released[ia] = np.maximum(cur.released_liquid[ib] - prev.released_liquid[ia], 0.0)
        seen = np.zeros(len(prev.id))
        pp = ~(prev.bridge_pairs[:, 1] >= 0xFFFFFF00)
        before = {tuple(p) for p in prev.bridge_pairs[pp]}
        after = {tuple(p) for p in cur.bridge_pairs[~(cur.bridge_pairs[:, 1] >= 0xFFFFFF00)]}
        for a, b in before - after:
            for i in (a, b):
                j = np.searchsorted(prev.id, i)
                seen[j] += 0.5
        for name, w in (("counted", counted), ("released", released), ("seen", seen)):
            totals[name] += w.sum()
            dist[name] += (w * d).sum() / rms
            liquid[name] += (w * prev.liquid).sum() / mean_liquid
            core[name] += w[rank < fifth].sum()
            outer[name] += w[rank >= len(d) - fifth].sum()
        prev = cur
    print(f"{run_dir}: {len(frames) - first} frame intervals from t = {times[first - 1]:g} s")
    for name in names:
        n = totals[name]
        rate = f"liquid/s {n / seconds:9.3g}" if name == "released" else f"ruptures/s {n / seconds:9.0f}"
        print(f"  {name:8s} {rate}   distance/rms {dist[name] / n:.3f}   "
              f"liquid of the rupturing particles/mean {liquid[name] / n:.3f}   "
              f"in the core fifth {core[name] / n:.3f}   in the outer fifth {outer[name] / n:.3f}")
    print(f"  seen / counted: {totals['seen'] / totals['counted']:.3f}")


def maps_figure(runs, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    panels = (("liquid_per_particle", "liquid per particle [nl]", 1e12, "Blues"),
              ("rupture_rate", "ruptures [1/(cm$^3$ s)]", 1e-6, "Reds"),
              ("liquid_release_rate", "liquid released [1/s]", 1.0, "Purples"))
    fig, axes = plt.subplots(len(runs), 3, figsize=(10.5, 3.3 * len(runs)), squeeze=False)
    for r, run in enumerate(runs):
        path = os.path.join(run, "analysis", "maps.csv")
        with open(path) as f:
            f.readline()
            names = f.readline().strip().split(",")
        data = np.genfromtxt(path, delimiter=",", skip_header=2)
        col = {n: k for k, n in enumerate(names)}
        xs, ys = np.unique(data[:, col["x"]]), np.unique(data[:, col["y"]])
        for c, (name, label, scale, cmap) in enumerate(panels):
            ax = axes[r][c]
            if name not in col:
                ax.set_axis_off()
                continue
            z = data[:, col[name]].reshape(len(ys), len(xs)) * scale
            im = ax.pcolormesh(xs * 1e3, ys * 1e3, z, cmap=cmap, shading="nearest")
            fig.colorbar(im, ax=ax, label=label)
            ax.set_aspect("equal")
            ax.set_title(f"{os.path.basename(os.path.normpath(run))}: {name.replace('_', ' ')}",
                         fontsize=8)
            ax.set_xlabel("x [mm]")
            ax.set_ylabel("y [mm]")
    fig.tight_layout()
    fig.savefig(out, dpi=80)
    print(f"figure {out}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--from", dest="t_from", type=float, default=2.0,
                    help="start of the window [s] (default 2)")
    ap.add_argument("--figure", help="draw the runs' maps side by side into this PNG")
    args = ap.parse_args()
    for r in args.runs:
        census(r, args.t_from)
    if args.figure:
        maps_figure(args.runs, args.figure)


if __name__ == "__main__":
    main()
