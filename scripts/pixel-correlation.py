#!/usr/bin/env python3
"""How correlated the pixel errors of a renderer are, from renders of one
scene with many seeds.

usage: pixel-correlation.py 'DIR/*.pfm'

Prints, per channel, the variance of the image mean over the seeds divided
by the mean per-pixel variance over N pixels: 1 when the pixels' errors are
independent, 1 + (N - 1) rho for a common correlation rho. The same for the
means of 8x8 blocks. Each ratio is a ratio of variance estimates: with S
seeds its standard error is at least sqrt(2 / (S - 1)) (Gaussian noise;
more with heavy tails), so use hundreds of seeds. Needs numpy (the venv
that bench/mitsuba-cornell.sh makes at target/mitsuba-venv has it).

Renders for it: kernel scene.bin -o DIR/sNNN.pfm --spp 16 --seed NNN -q
"""
import glob
import sys

import numpy as np


def read_pfm(path):
    with open(path, "rb") as f:
        if f.readline().strip() != b"PF":
            sys.exit(f"{path}: not a colour PFM")
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        data = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4")
    return data.reshape(h, w, 3).astype(np.float64)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    files = sorted(glob.glob(sys.argv[1]))
    if len(files) < 3:
        sys.exit(f"{sys.argv[1]}: need at least 3 images, found {len(files)}")
    ims = np.stack([read_pfm(f) for f in files])  # seeds, H, W, 3
    s, h, w = ims.shape[:3]
    pixel_var = ims.var(axis=0, ddof=1).mean(axis=(0, 1))
    mean_var = ims.mean(axis=(1, 2)).var(axis=0, ddof=1)
    print(f"{s} seeds, {w}x{h}: Var(image mean) / (pixel variance / N), R G B:",
          np.round(mean_var / (pixel_var / (w * h)), 3))
    b = 8
    blocks = ims[:, : h // b * b, : w // b * b].reshape(s, h // b, b, w // b, b, 3).mean(axis=(2, 4))
    block_var = blocks.var(axis=0, ddof=1).mean(axis=(0, 1))
    print(f"  the same for {b}x{b} block means:", np.round(block_var / (pixel_var / (b * b)), 3))


if __name__ == "__main__":
    main()
