#!/usr/bin/env python3
"""Generates the assets used by the example scenes and the test inputs.

Run from anywhere:  python3 scenes/assets/generate.py
Standard library only; the output is deterministic (byte for byte), so the
generated files can be committed and re-checked with `git diff`.

Conventions (from SEMANTICS.md):
- Texture coordinate (0,0) is the image's bottom-left, as in OBJ. A PNG
  stores its top row first, so row 0 of a PNG is v = 1 - 0.5/h.
- Normal maps are tangent space, rgb = (n + 1) / 2, linear.
- OBJ faces are counter-clockwise seen from outside, and the OBJ texture
  parametrisation is chosen so that (dp/du, dp/dv, n) is right-handed.

Files written next to this script:
  checker.png       8x8 RGB checkerboard of two colours (albedo, sRGB).
  uv-test.png       2x2 RGB: bottom-left red, bottom-right green,
                    top-left blue, top-right white (orientation tests).
  normal-bumps.png  64x64 tangent-space normal map of a 4x4 grid of domes.
  normal-flat.png   4x4 flat normal map, every texel (128,128,255).
  height.png        64x64 RGB height map: R = 4x4 grid of domes,
                    G = 8 sinusoidal ridges along u, B = 0.
  sharpness.png     64x64 RGB: G = four bands along u (32, 96, 160, 255),
                    R = 255 - G, B = 0.
  torus.obj         torus (R = 1, r = 0.35) around the y axis, 30 x 16 quads
                    (960 triangles) with per-vertex normals and uvs.
  limit-16385x1.png 16385 x 1 RGB image, one texel wider than the texture
                    limit (SEMANTICS 1); only for tests/in/err.
"""

import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


# --------------------------------------------------------------------------
# PNG writing (8-bit RGB, no interlace, filter type 0 on every row)
# --------------------------------------------------------------------------

def _chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)


def write_png(name, width, height, pixel):
    """pixel(x, y) -> (r, g, b) with 0 <= r, g, b <= 255; y = 0 is the TOP row."""
    raw = bytearray()
    for y in range(height):
        raw.append(0)  # filter: none
        for x in range(width):
            r, g, b = pixel(x, y)
            raw += bytes((r, g, b))
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    data = (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", ihdr)
            + _chunk(b"IDAT", zlib.compress(bytes(raw), 9)) + _chunk(b"IEND", b""))
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)


def to_byte(x):
    """[0, 1] -> 0..255, rounding to nearest."""
    return max(0, min(255, int(math.floor(x * 255.0 + 0.5))))


def uv_of(x, y, w, h):
    """Texel centre (x, y) of a w x h image (y = 0 is the top row) -> (u, v)."""
    return (x + 0.5) / w, 1.0 - (y + 0.5) / h


# --------------------------------------------------------------------------
# Height fields (functions of u, v in [0, 1])
# --------------------------------------------------------------------------

DOMES = 4          # domes per side
DOME_RADIUS = 0.4  # radius of one dome, in units of its cell


def dome_height(u, v):
    """A grid of DOMES x DOMES smooth domes, height in [0, 1]."""
    cu = (u * DOMES) % 1.0 - 0.5
    cv = (v * DOMES) % 1.0 - 0.5
    d2 = (cu * cu + cv * cv) / (DOME_RADIUS * DOME_RADIUS)
    return 1.0 - d2 if d2 < 1.0 else 0.0


def dome_gradient(u, v):
    """(dh/du, dh/dv) of dome_height, analytic."""
    cu = (u * DOMES) % 1.0 - 0.5
    cv = (v * DOMES) % 1.0 - 0.5
    d2 = (cu * cu + cv * cv) / (DOME_RADIUS * DOME_RADIUS)
    if d2 >= 1.0:
        return 0.0, 0.0
    k = -2.0 * DOMES / (DOME_RADIUS * DOME_RADIUS)
    return k * cu, k * cv


def ridge_height(u, v):
    """Eight sinusoidal ridges along u, height in [0, 1]."""
    return 0.5 - 0.5 * math.cos(2.0 * math.pi * 8.0 * u)


# --------------------------------------------------------------------------
# Images
# --------------------------------------------------------------------------

def checker():
    a, b = (235, 235, 220), (40, 80, 190)
    write_png("checker.png", 8, 8, lambda x, y: a if (x + y) % 2 == 0 else b)


def uv_test():
    # PNG row 0 is the top of the image, i.e. v near 1.
    colours = {(0, 0): (0, 0, 255), (1, 0): (255, 255, 255),   # top: blue, white
               (0, 1): (255, 0, 0), (1, 1): (0, 255, 0)}       # bottom: red, green
    write_png("uv-test.png", 2, 2, lambda x, y: colours[(x, y)])


def normal_bumps():
    n_px = 64
    # Tangent-space slope scale: how steep the domes look.
    strength = 0.08

    def px(x, y):
        u, v = uv_of(x, y, n_px, n_px)
        du, dv = dome_gradient(u, v)
        nx, ny, nz = -strength * du, -strength * dv, 1.0
        inv = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
        return tuple(to_byte((c * inv + 1.0) * 0.5) for c in (nx, ny, nz))

    write_png("normal-bumps.png", n_px, n_px, px)


def normal_flat():
    write_png("normal-flat.png", 4, 4, lambda x, y: (128, 128, 255))


def height():
    n_px = 64

    def px(x, y):
        u, v = uv_of(x, y, n_px, n_px)
        return to_byte(dome_height(u, v)), to_byte(ridge_height(u, v)), 0

    write_png("height.png", n_px, n_px, px)


def sharpness():
    n_px = 64
    bands = (32, 96, 160, 255)

    def px(x, y):
        g = bands[x * len(bands) // n_px]
        return 255 - g, g, 0

    write_png("sharpness.png", n_px, n_px, px)


def limit_image():
    write_png("limit-16385x1.png", 16385, 1, lambda x, y: (128, 128, 128))


# --------------------------------------------------------------------------
# Torus OBJ
# --------------------------------------------------------------------------

def fmt(x):
    s = "%.3f" % x
    s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def torus():
    big_r, small_r = 1.0, 0.35
    nu, nv = 30, 16  # segments around the y axis, around the tube

    def point(i, j):
        th = 2.0 * math.pi * i / nu
        ph = 2.0 * math.pi * j / nv
        ring = big_r + small_r * math.cos(ph)
        # z = -ring sin(th): u runs clockwise seen from +y, which makes
        # dp/du x dp/dv point outwards (right-handed tangent frame).
        p = (ring * math.cos(th), small_r * math.sin(ph), -ring * math.sin(th))
        n = (math.cos(ph) * math.cos(th), math.sin(ph), -math.cos(ph) * math.sin(th))
        return p, n

    lines = ["# Torus R=1 r=0.35 around the y axis, %d x %d quads (%d triangles)."
             % (nu, nv, 2 * nu * nv),
             "# Generated by generate.py. Faces are CCW seen from outside."]
    # Positions and normals: one per (i mod nu, j mod nv); uvs: (nu+1) x (nv+1)
    # so that the seams get u = 1 and v = 1.
    pts = {}
    for j in range(nv):
        for i in range(nu):
            p, n = point(i, j)
            pts[(i, j)] = p
            lines.append("v %s %s %s" % tuple(fmt(c) for c in p))
    for j in range(nv):
        for i in range(nu):
            _, n = point(i, j)
            lines.append("vn %s %s %s" % tuple(fmt(c) for c in n))
    for j in range(nv + 1):
        for i in range(nu + 1):
            lines.append("vt %s %s" % (fmt(i / nu), fmt(j / nv)))

    def pv(i, j):   # 1-based position/normal index
        return (j % nv) * nu + (i % nu) + 1

    def tv(i, j):   # 1-based uv index
        return j * (nu + 1) + i + 1

    for j in range(nv):
        for i in range(nu):
            quad = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
            # Check the winding: the face normal agrees with the vertex normal.
            a, b, c = (pts[(q[0] % nu, q[1] % nv)] for q in quad[:3])
            e1 = [b[k] - a[k] for k in range(3)]
            e2 = [c[k] - a[k] for k in range(3)]
            fn = (e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                  e1[0] * e2[1] - e1[1] * e2[0])
            _, n0 = point(i, j)
            assert sum(fn[k] * n0[k] for k in range(3)) > 0.0, "torus winding"
            lines.append("f " + " ".join("%d/%d/%d" % (pv(*q), tv(*q), pv(*q)) for q in quad))

    with open(os.path.join(HERE, "torus.obj"), "w", newline="\n") as f:
        f.write("\n".join(lines) + "\n")


def main():
    checker()
    uv_test()
    normal_bumps()
    normal_flat()
    height()
    sharpness()
    limit_image()
    torus()


if __name__ == "__main__":
    main()
