#!/usr/bin/python3
"""Do the beads stick to the drum's cylinder wall? (docs/validation.md, finding 7)

The thesis (section 3.2.2) has beads sticking to the cylinder "all the way around" once the wall
bridges are strong enough. A bead at the top of the turning drum, held to the wall by its wall
bridge alone, stays there while the bridge's force at contact exceeds its weight less the
centripetal pull of the wall:

    alpha F_c  >  m (g - omega^2 R)        (F_c = 2 pi r_p gamma cos theta, thesis Eq. 6)

and the top is the hardest place on the wall (elsewhere only g's normal part pulls it off). This
script prints that threshold for each run and counts, over the frames from T_FROM on, the beads
touching the cylinder (centre within 1.05 r_p of it) above the drum's centre (y > 0) and in its
top quarter (y > R cos 45 deg): beads carried up the wall beyond the bed.

  /usr/bin/python3 scripts/wall_sticking.py RUN_DIR [RUN_DIR ...] [--from T_FROM]
                                            [--figure OUT.png]

With --figure it draws the last frame of each run side by side, in the drum's cross-section, the
beads touching the cylinder above the drum's centre in red.

Reads the frames with the Python module of the build in build/ (build/python).
"""
import argparse
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build",
                                "python"))
import wetdem  # noqa: E402


def alpha_hang(case):
    # the force factor alpha above which a lone bead hangs at the top of the turning drum
    p, liq, drum = case["particles"], case["liquid"], case["drum"]
    r, rho = p["radius"], p["density"]
    g = -case["simulation"]["gravity"][1]
    omega = drum["rpm"] * 2.0 * math.pi / 60.0
    radius = 0.5 * drum["diameter"]
    mass = rho * 4.0 / 3.0 * math.pi * r ** 3
    f_c = 2.0 * math.pi * r * liq["surface_tension"] * math.cos(math.radians(liq["contact_angle"]))
    return mass * (g - omega ** 2 * radius) / f_c


def upper_wall(case, frame):
    # masks of the beads touching the cylinder above the drum's centre and in its top quarter
    radius = 0.5 * case["drum"]["diameter"]
    x, y = frame.position[:, 0], frame.position[:, 1]
    touching = np.hypot(x, y) > radius - 1.05 * case["particles"]["radius"]
    return touching & (y > 0.0), touching & (y > radius * math.cos(math.pi / 4))


def on_wall(run, t_from):
    frames = run.frames
    first = int(np.searchsorted(frames.times, t_from - 1e-9))
    above, top, n = 0.0, 0.0, 0
    for k in range(first, len(frames)):
        a, t = upper_wall(run.case, frames[k])
        above += np.count_nonzero(a)
        top += np.count_nonzero(t)
        n += 1
    if n == 0:
        raise SystemExit(f"{run.directory}: no frames from t = {t_from} s on")
    return above / n, top / n, n


def alpha_of(case):  # the wall bridges' force factor, or None without wall bridges
    drum = case["drum"]
    return drum["bridge_force_factor"] if drum["cylinder_bridges"] else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--from", dest="t_from", type=float, default=4.0)
    ap.add_argument("--figure")
    a = ap.parse_args()
    print("run, alpha, alpha at which a lone bead hangs at the top, beads on the wall above the "
          "centre, in the top quarter (per frame), frames")
    for d in a.runs:
        run = wetdem.open(d)
        above, top, n = on_wall(run, a.t_from)
        print(f"{d}, {alpha_of(run.case)}, {alpha_hang(run.case):.3f}, {above:.1f}, {top:.1f}, {n}")
    if a.figure:
        figure(a.runs, a.figure)


def figure(runs, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(runs), figsize=(3.2 * len(runs), 3.4), squeeze=False)
    for ax, d in zip(axes[0], runs):
        run = wetdem.open(d)
        radius = 0.5 * run.case["drum"]["diameter"]
        f = run.frames[-1]
        x, y = f.position[:, 0], f.position[:, 1]
        up, _ = upper_wall(run.case, f)
        ax.scatter(x[~up] * 1e3, y[~up] * 1e3, s=0.6, color="0.45", linewidths=0)
        ax.scatter(x[up] * 1e3, y[up] * 1e3, s=2.0, color="tab:red", linewidths=0)
        t = np.linspace(0.0, 2.0 * math.pi, 200)
        ax.plot(radius * 1e3 * np.cos(t), radius * 1e3 * np.sin(t), color="0.2", lw=0.6)
        alpha = alpha_of(run.case)
        label = "no wall bridges" if alpha is None else f"alpha = {alpha}"
        ax.set_title(f"{label}, t = {f.time:.1f} s", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle("Beads on the cylinder above the drum's centre (red); the drum turns "
                 "anticlockwise", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    main()
