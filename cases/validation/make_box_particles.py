#!/usr/bin/env python3
"""Writes box_settling.csv: 200 glass beads (r = 1.25 mm) on a 5 x 5 x 8 grid with 3 mm spacing in
a 16 mm x 16 mm box, each jittered by up to 0.2 mm in x and z (a fixed seed) so that the columns
collapse into a random packing, each carrying the thesis' film of 654.5 nl (4 ml / 6112)."""
import random

rng = random.Random(2020)
radius = 1.25e-3
film = 4e-6 / 6112
rows = []
for iy in range(8):
    for iz in range(5):
        for ix in range(5):
            x = 2e-3 + 3e-3 * ix + rng.uniform(-2e-4, 2e-4)
            z = 2e-3 + 3e-3 * iz + rng.uniform(-2e-4, 2e-4)
            y = 2e-3 + 3e-3 * iy
            rows.append((x, y, z))
with open("box_settling.csv", "w") as out:
    out.write("# 200 glass beads on a jittered grid in a 16 mm x 16 mm box; written by "
              "make_box_particles.py\n")
    out.write("id,x,y,z,vx,vy,vz,wx,wy,wz,radius,film_volume\n")
    for k, (x, y, z) in enumerate(rows):
        out.write(f"{k},{x:.9g},{y:.9g},{z:.9g},0,0,0,0,0,0,{radius},{film:.9g}\n")
