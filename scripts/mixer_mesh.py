#!/usr/bin/python3
"""The paddle of a horizontal bladed mixer as a triangle mesh (binary STL, metres).

A hub (a closed prism of `hub_segments` facets, radius `hub`) along z from z = `clearance` to
L - `clearance`, and `blades` flat paddles on it at equal angles, each a closed bar from the hub
out to radius `tip`, `thickness` thick and as long as the hub along z. The vessel is the thesis'
drum, standing (drum.rpm = 0, its analytic cylinder and end plates); the paddle turns about the
drum's axis z (cases/mixer/paddle_mixer_*.toml). The clearances are below a bead's diameter
(2.5 mm): no bead is caught between a blade and a wall. All normals point outwards.

  /usr/bin/python3 scripts/mixer_mesh.py OUT_DIR [--length 0.022] [--blades 4] [--hub 0.008]
      [--tip 0.0545] [--thickness 0.004] [--clearance 0.001] [--hub-segments 24]

writes OUT_DIR/mixer_paddle.stl.
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from drum_mesh import write_stl  # noqa: E402  (the same binary STL writer)


def prism(polygon, z0, z1):
    """A closed prism over a convex polygon (counter-clockwise seen from +z), outward normals."""
    n = len(polygon)
    bottom = [(x, y, z0) for x, y in polygon]
    top = [(x, y, z1) for x, y in polygon]
    out = []
    for k in range(1, n - 1):  # the caps, fanned from the first corner
        out.append((bottom[0], bottom[k + 1], bottom[k]))  # facing -z
        out.append((top[0], top[k], top[k + 1]))  # facing +z
    for k in range(n):  # the sides, facing out
        j = (k + 1) % n
        out.append((bottom[k], bottom[j], top[j]))
        out.append((bottom[k], top[j], top[k]))
    return out


def blade(angle, inner, tip, thickness):
    """The blade's cross-section at `angle`: a rectangle from radius `inner` to `tip`."""
    e = (math.cos(angle), math.sin(angle))  # along the blade
    t = (-math.sin(angle), math.cos(angle))  # across it
    h = thickness / 2
    return [(inner * e[0] - h * t[0], inner * e[1] - h * t[1]),
            (tip * e[0] - h * t[0], tip * e[1] - h * t[1]),
            (tip * e[0] + h * t[0], tip * e[1] + h * t[1]),
            (inner * e[0] + h * t[0], inner * e[1] + h * t[1])]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("--length", type=float, default=0.022)
    ap.add_argument("--blades", type=int, default=4)
    ap.add_argument("--hub", type=float, default=0.008)
    ap.add_argument("--tip", type=float, default=0.0545)
    ap.add_argument("--thickness", type=float, default=0.004)
    ap.add_argument("--clearance", type=float, default=0.001)
    ap.add_argument("--hub-segments", type=int, default=24)
    a = ap.parse_args()
    if a.blades < 1:
        ap.error(f"--blades = {a.blades}: allowed at least 1")
    if a.hub_segments < 6:
        ap.error(f"--hub-segments = {a.hub_segments}: allowed at least 6")
    if not 0 < a.hub < a.tip:
        ap.error(f"--hub = {a.hub}, --tip = {a.tip}: allowed 0 < hub < tip")
    if not 0 <= 2 * a.clearance < a.length:
        ap.error(f"--clearance = {a.clearance}: allowed 0 <= 2 clearance < length = {a.length}")
    z0, z1 = a.clearance, a.length - a.clearance
    hub = [(a.hub * math.cos(2 * math.pi * k / a.hub_segments),
            a.hub * math.sin(2 * math.pi * k / a.hub_segments)) for k in range(a.hub_segments)]
    triangles = prism(hub, z0, z1)
    # (each blade starts inside the hub, so that no gap is left between them)
    for k in range(a.blades):
        triangles += prism(blade(2 * math.pi * k / a.blades, 0.5 * a.hub, a.tip, a.thickness),
                           z0, z1)
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, "mixer_paddle.stl")
    write_stl(path, f"wetdem mixer_paddle blades={a.blades} tip={a.tip}", triangles)
    print(f"{path}: {len(triangles)} triangles")


if __name__ == "__main__":
    main()
