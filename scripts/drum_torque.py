#!/usr/bin/python3
"""The drum's torque against the torque of gravity on its bed (issue 39's check of wall loads).

In steady rotation the bed's angular momentum about the drum's axis is constant, so the torque
the drum's walls put on the bed balances gravity's, and the bed's torque on the walls (the sum
of the turning walls' torque_z in walls.csv, engine/wall_loads.hpp) equals gravity's torque on
the bed about the axis:

    T_walls = sum_i m_i (x_i x g)_z = sum_i m_i (x_i g_y - y_i g_x)

(the bed's weight times the horizontal offset of its centre of mass, for g along -y). This
script averages both over the frames from T_FROM on (walls.csv at the frames' times) and prints
them, their ratio and the drive's power P = -T_walls Omega.

  /usr/bin/python3 scripts/drum_torque.py RUN_DIR [RUN_DIR ...] [--from 4.0]
"""
import argparse
import csv
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build",
                                "python"))
import wetdem  # noqa: E402


def turning_walls(case):
    names = set()
    if case["drum"].get("cylinder", True):
        names.add("cylinder")
    if case["drum"].get("end_plates", True):
        names.update({"front_plate", "back_plate"})
    for w in case.get("wall", []):
        if w.get("turns_with_drum", False):
            names.add(w["name"])
    return names


def wall_torque(run_dir, names, t_from):
    """The turning walls' torque_z summed per output time, from t_from on."""
    by_time = {}
    with open(os.path.join(run_dir, "walls.csv")) as f:
        rows = (line for line in f if not line.startswith("#"))
        for row in csv.DictReader(rows):
            t = float(row["time"])
            if t >= t_from - 1e-9 and row["wall"] in names:
                by_time[t] = by_time.get(t, 0.0) + float(row["torque_z"])
    return by_time


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--from", dest="t_from", type=float, default=4.0)
    a = ap.parse_args()
    print("run, outputs, wall torque mean [N m], its std, gravity torque mean [N m], ratio, "
          "power [W]")
    for d in a.runs:
        run = wetdem.open(d)
        case = run.case
        g = case["simulation"]["gravity"]
        rho = case["particles"]["density"]
        torque = wall_torque(d, turning_walls(case), a.t_from)
        frames = run.frames
        gravity = []
        for k in range(len(frames)):
            t = frames.times[k]
            if t < a.t_from - 1e-9:
                continue
            fr = frames[k]
            m = rho * 4.0 / 3.0 * math.pi * fr.radius ** 3
            x, y = fr.position[:, 0], fr.position[:, 1]
            gravity.append(float(np.sum(m * (x * g[1] - y * g[0]))))
        walls = np.array(list(torque.values()))
        if len(walls) == 0 or not gravity:
            raise SystemExit(f"{d}: no outputs from t = {a.t_from} s on")
        omega = case["drum"]["rpm"] * 2.0 * math.pi / 60.0
        tw, tg = walls.mean(), float(np.mean(gravity))
        print(f"{d}, {len(walls)}, {tw:.6g}, {walls.std(ddof=1):.3g}, {tg:.6g}, {tw / tg:.4f}, "
              f"{-tw * omega:.4g}")


if __name__ == "__main__":
    main()
