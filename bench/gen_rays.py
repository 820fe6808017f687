#!/usr/bin/env python3
"""Writes N incoherent rays for `kernel trace`, deterministic by seed.

usage: gen_rays.py N OUT.bin --box X0 Y0 Z0 X1 Y1 Z1 [--seed S] [--margin M]

Origins are uniform in the box grown by M times its largest side on every
side (default 0.25, so most rays start near the geometry and some outside
it); directions are uniform on the unit sphere. Each ray is 24 bytes,
little-endian f32: ox oy oz dx dy dz. The same arguments give the same
bytes on any machine (Python's Mersenne Twister, stdlib only).
"""
import argparse
import math
import random
import struct
import sys
from array import array


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("n", type=int, help="number of rays")
    p.add_argument("out", help="output file")
    p.add_argument("--box", type=float, nargs=6, required=True,
                   metavar=("X0", "Y0", "Z0", "X1", "Y1", "Z1"))
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--margin", type=float, default=0.25)
    a = p.parse_args()
    if a.n < 0:
        sys.exit("gen_rays.py: N must be >= 0")
    lo, hi = a.box[:3], a.box[3:]
    if any(h < l for l, h in zip(lo, hi)):
        sys.exit("gen_rays.py: the box's min exceeds its max")
    grow = a.margin * max(h - l for l, h in zip(lo, hi))
    lo = [l - grow for l in lo]
    size = [h + grow - l for l, h in zip(lo, hi)]
    rng = random.Random(a.seed)
    u = rng.random
    buf = array("f")
    for _ in range(a.n):
        # Uniform on the sphere: z uniform in [-1, 1], azimuth uniform.
        z = 2.0 * u() - 1.0
        phi = 2.0 * math.pi * u()
        r = math.sqrt(max(0.0, 1.0 - z * z))
        buf.extend((lo[0] + size[0] * u(), lo[1] + size[1] * u(), lo[2] + size[2] * u(),
                    r * math.cos(phi), r * math.sin(phi), z))
    if sys.byteorder != "little":
        buf.byteswap()
    assert buf.itemsize == 4 and struct.calcsize("<f") == 4
    with open(a.out, "wb") as f:
        buf.tofile(f)


if __name__ == "__main__":
    main()
