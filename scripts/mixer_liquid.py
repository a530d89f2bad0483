#!/usr/bin/python3
"""Where the liquid goes in the mixers (issue 39): the thesis' liquid measures side by side.

Reads each run directory's summary.json (`wetdem analyze`, over its mean window) and prints one
row per run: the window, the angle of repose (upper window), the flowing layer's depth, the mean
liquid of the bed's five shells from its centre outwards (each over the bed's mean: 1 = even),
the liquid of the beads at the highest strain rate and its correlation with the strain rate
(thesis 3.2.3, Figure 27), the ruptures per second, the share of the liquid in bridges, the mean
bridge volume over V_max, the wall bridges, and the drive's torque about the axis and its power
(the paddle's where there is one, else the drum's turning walls': engine/wall_loads.hpp). Dry runs print their angle, the
flowing layer and the drive only.

  /usr/bin/python3 scripts/mixer_liquid.py [--markdown] RUN_DIR [RUN_DIR ...]

(--markdown: the same rows as a Markdown table, for docs/scenes.md.)
"""
import json
import os
import sys


def drive(summary):
    """The torque about the drum's axis of the walls that turn (the drum's, else a paddle's) and
    the power the drive delivers: -T_z Omega."""
    loads = summary.get("wall_loads", {})
    walls = loads.get("walls", {})
    if "paddle" in walls:  # (its torque about its pivot, the drum's axis)
        t = walls["paddle"]["torque"][2]
        omega = 2.6179938779914944  # 25 RPM, cases/mixer/paddle_mixer.toml
        return t, -t * omega
    if "drum" in loads:
        return loads["drum"]["torque_axis_mean"], loads["drum"]["power_mean"]
    return float("nan"), float("nan")


def main():
    args = sys.argv[1:]
    markdown = "--markdown" in args
    runs = [a for a in args if a != "--markdown"]
    if not runs:
        sys.exit(__doc__)
    header = ["run", "window [s]", "angle [deg]", "flowing layer [mm]",
              "liquid shells (centre to outside)", "liquid at highest strain rate",
              "liquid-strain correlation", "ruptures [1/s]", "liquid in bridges",
              "mean V_b / V_max", "wall bridges", "torque [N m]", "power [W]"]
    if markdown:
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
    else:
        print(", ".join(header))
    for run in runs:
        with open(os.path.join(run, "summary.json")) as f:
            s = json.load(f)
        m = s.get("migration", {})
        b = s.get("bridges", {})
        window = s.get("wall_loads", {}).get("window", [s.get("time_first"), s.get("time_last")])
        torque, power = drive(s)
        name = os.path.basename(os.path.normpath(run))
        shells = " ".join(f"{v:.3f}" for v in m.get("liquid_shells", []))
        wet = bool(b)
        row = [name, f"{window[0]:g}-{window[1]:g}", f"{s['angle_of_repose_mean']:.2f}",
               f"{1e3 * m['flowing_layer_depth']:.2f}" if m.get("flowing_layer_depth") else "-"]
        if wet:
            row += [shells, f"{m['liquid_at_highest_strain_rate']:.3f}",
                    f"{m['liquid_strain_correlation']:.3f}", f"{m['ruptures_per_second']:.0f}",
                    f"{b['liquid_in_bridges_fraction']:.3f}", f"{b['mean_volume_over_vmax']:.3f}",
                    f"{b['wall_bridges_per_frame']:.0f}"]
        else:
            row += ["-"] * 7
        row += [f"{torque:.5f}", f"{power:.4f}"]
        print("| " + " | ".join(row) + " |" if markdown else ", ".join(row))


if __name__ == "__main__":
    main()
