#!/usr/bin/env python3
"""Writes a grid OBJ of N x N quads (2 N^2 triangles) with normals and uvs.

usage: gen_grid_obj.py N OUT.obj     (N = 708 gives 1,002,528 triangles)
"""
import math
import sys

n = int(sys.argv[1])
out = sys.argv[2]
with open(out, "w") as f:
    w = f.write
    for j in range(n + 1):
        for i in range(n + 1):
            x, z = i / n, j / n
            y = 0.05 * math.sin(6.0 * x) * math.cos(6.0 * z)
            w(f"v {x:.6f} {y:.6f} {z:.6f}\n")
    for j in range(n + 1):
        for i in range(n + 1):
            w(f"vt {i / n:.6f} {j / n:.6f}\n")
    w("vn 0 1 0\n")
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i + 1
            b, c, d = a + 1, a + n + 2, a + n + 1
            w(f"f {a}/{a}/1 {d}/{d}/1 {c}/{c}/1 {b}/{b}/1\n")
