#!/usr/bin/python3
"""The thesis' drum as triangle meshes (binary STL, metres): its cylinder and its two end plates.

The cylinder of diameter D and length L along z (from z = 0 to L) is a ring of `segments` flat
facets in rows about `spacing` long, each cell two triangles, its vertices on the circle of
radius D/2 (the facets' middles lie D/2 (1 - cos(pi/segments)) inside it: 9.2 um for D = 121 mm
and 180 segments, 0.7 % of a bead's radius). Each end plate is a disc of rings `spacing`
apart, the rim the cylinder's polygon. The triangles are compact (no long slivers, which would
make the triangle grid's cells, sized by the median edge, as long as they are) and about a
bead's size: finer ones only add candidates to every contact query. With --lifters N the cylinder gets N lifters, bars of the given
height and thickness along the whole length, standing on the wall at equal angles (a drum with
lifters, as in granulators and dryers).

  /usr/bin/python3 scripts/drum_mesh.py OUT_DIR [--diameter 0.121] [--length 0.022]
      [--segments 180] [--spacing 0.004] [--lifters 0 --lifter-height 0.01 --lifter-thickness 0.004]

writes OUT_DIR/drum_cylinder.stl, OUT_DIR/drum_front_plate.stl (z = 0) and
OUT_DIR/drum_back_plate.stl (z = L), the analytic drum's three walls in its order (with lifters
OUT_DIR/drum_cylinder_lifters.stl in place of the plain cylinder).
"""
import argparse
import math
import os
import struct


def write_stl(path, name, triangles):
    """Binary STL: an 80-byte header, the count, per triangle its normal, 3 corners, 2 bytes."""
    with open(path, "wb") as out:
        out.write(name.encode("ascii")[:80].ljust(80, b"\0"))
        out.write(struct.pack("<I", len(triangles)))
        for a, b, c in triangles:
            u = [b[k] - a[k] for k in range(3)]
            v = [c[k] - a[k] for k in range(3)]
            n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
            length = math.sqrt(sum(x * x for x in n))
            n = [x / length for x in n]
            out.write(struct.pack("<12fH", *n, *a, *b, *c, 0))


def ring(radius, segments, z):
    return [(radius * math.cos(2 * math.pi * k / segments),
             radius * math.sin(2 * math.pi * k / segments), z) for k in range(segments)]


def cylinder(radius, length, segments, spacing):
    """Facets whose normals point to the axis (into the drum), in rows about `spacing` long."""
    rows = max(1, round(length / spacing))
    levels = [ring(radius, segments, length * i / rows) for i in range(rows + 1)]
    out = []
    for low, high in zip(levels, levels[1:]):
        for k in range(segments):
            j = (k + 1) % segments
            out.append((low[k], high[k], high[j]))
            out.append((low[k], high[j], low[j]))
    return out


def zip_rings(inner, outer):
    """The band between two rings of points (each counter-clockwise from angle 0): the next point
    taken from the ring whose next point comes first by angle."""
    def angle(ring, k):
        return 2 * math.pi * k / len(ring)
    out, i, j = [], 0, 0
    while i < len(inner) or j < len(outer):
        if j < len(outer) and (i == len(inner) or angle(outer, j + 1) <= angle(inner, i + 1)):
            out.append((inner[i % len(inner)], outer[j % len(outer)], outer[(j + 1) % len(outer)]))
            j += 1
        else:
            out.append((inner[i % len(inner)], outer[j % len(outer)], inner[(i + 1) % len(inner)]))
            i += 1
    return out


def disc(radius, segments, spacing, z, facing_up):
    """A disc of rings `spacing` apart, each with points about as far apart as its neighbours
    (segments on the rim), fanned from the axis in the middle: compact triangles, so that the
    triangle grid's cells stay about one spacing wide."""
    rings = max(1, round(radius / spacing))
    levels = [ring(radius * k / rings, max(6, round(segments * k / rings)), z)
              for k in range(1, rings + 1)]
    centre = (0.0, 0.0, z)
    out = [(centre, levels[0][k], levels[0][(k + 1) % len(levels[0])])
           for k in range(len(levels[0]))]
    for inner, outer in zip(levels, levels[1:]):
        out += zip_rings(inner, outer)
    return out if facing_up else [(a, c, b) for a, b, c in out]


def lifter(radius, length, height, thickness, angle):
    """A closed bar on the wall at `angle`: radially from radius - height out to the wall (and a
    little beyond it, so that no gap is left between the bar and the facets), thickness wide,
    along the whole length; outward normals."""
    e = (math.cos(angle), math.sin(angle))  # radial
    t = (-math.sin(angle), math.cos(angle))  # across

    def corner(rad, side, z):
        return (rad * e[0] + side * t[0], rad * e[1] + side * t[1], z)

    inner, outer, h = radius - height, radius + 0.001, thickness / 2
    c = [corner(r, s, z) for r in (inner, outer) for s in (-h, h) for z in (0.0, length)]
    # c index: 4 r + 2 s + z
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    out = []
    for a, b, cc, d in quads:
        out.append((c[a], c[b], c[cc]))
        out.append((c[a], c[cc], c[d]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("--diameter", type=float, default=0.121)
    ap.add_argument("--length", type=float, default=0.022)
    ap.add_argument("--segments", type=int, default=180)
    ap.add_argument("--spacing", type=float, default=0.004,
                    help="the rows' length along the axis and the plates' ring spacing [m]")
    ap.add_argument("--lifters", type=int, default=0)
    ap.add_argument("--lifter-height", type=float, default=0.01)
    ap.add_argument("--lifter-thickness", type=float, default=0.004)
    a = ap.parse_args()
    if a.segments < 8:
        ap.error(f"--segments = {a.segments}: allowed at least 8")
    os.makedirs(a.out, exist_ok=True)
    r = a.diameter / 2
    shell = cylinder(r, a.length, a.segments, a.spacing)
    name = "drum_cylinder"
    if a.lifters > 0:
        for k in range(a.lifters):
            shell += lifter(r, a.length, a.lifter_height, a.lifter_thickness,
                            2 * math.pi * (k + 0.5) / a.lifters)
        name = "drum_cylinder_lifters"
    write_stl(os.path.join(a.out, name + ".stl"), f"wetdem {name} D={a.diameter} L={a.length}",
              shell)
    counts = []
    for name_plate, z, up in (("drum_front_plate", 0.0, True), ("drum_back_plate", a.length, False)):
        # the disc at z = 0 faces +z, the one at z = L faces -z (into the drum)
        disc_triangles = disc(r, a.segments, a.spacing, z, up)
        write_stl(os.path.join(a.out, name_plate + ".stl"),
                  f"wetdem {name_plate} D={a.diameter} z={z}", disc_triangles)
        counts.append(f"{name_plate}.stl ({len(disc_triangles)} triangles)")
    print(f"{a.out}: {name}.stl ({len(shell)} triangles), " + ", ".join(counts))

if __name__ == "__main__":
    main()
