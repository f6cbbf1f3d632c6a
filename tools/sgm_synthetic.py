#!/usr/bin/env python3
"""A synthetic rectified stereo pair with exact ground truth, for comparing
`pileseg stereo` with OpenCV (tools/sgm_compare.py): textured planar layers (a slanted
background, a slanted box, fronto-parallel boxes), so there are slants, depth edges and
occlusions. The texture is a smooth random-dot field evaluated exactly at every sample,
so fractional disparities are exact. Writes left.png, right.png (8-bit grey) and gt.pfm
(left-reference disparity, pixels) into OUT_DIR.

    python3 tools/sgm_synthetic.py OUT_DIR [--width 640 --height 480
        --min-disp 0 --num-disp 64 --seed 1 --noise 2.0]

Needs `pip install numpy opencv-python`.
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sgm_pfm import write_pfm  # noqa: E402


class DotTexture:
    """One Gaussian dot (sigma 0.9 px) per 2.5 px cell, jittered, random signed amplitude."""

    def __init__(self, width, height, rng, cell=2.5, sigma=0.9, margin=200.0):
        self.cell, self.sigma, self.margin = cell, sigma, margin
        self.cols = int(np.ceil((width + 2 * margin) / cell)) + 1
        self.rows = int(np.ceil((height + 2 * margin) / cell)) + 1
        gx, gy = np.meshgrid(np.arange(self.cols), np.arange(self.rows))
        self.dx = gx * cell - margin + rng.uniform(0, cell, gx.shape)
        self.dy = gy * cell - margin + rng.uniform(0, cell, gy.shape)
        self.amp = rng.uniform(-1, 1, gx.shape)

    def at(self, x, y):
        gx = np.floor((x + self.margin) / self.cell).astype(int)
        gy = np.floor((y + self.margin) / self.cell).astype(int)
        total = np.zeros_like(x, dtype=np.float64)
        for oy in range(-2, 3):
            for ox in range(-2, 3):
                cx = np.clip(gx + ox, 0, self.cols - 1)
                cy = np.clip(gy + oy, 0, self.rows - 1)
                r2 = (x - self.dx[cy, cx]) ** 2 + (y - self.dy[cy, cx]) ** 2
                total += self.amp[cy, cx] * np.exp(-r2 / (2 * self.sigma ** 2))
        return total


def render(width, height, layers, rng, noise):
    """layers: back to front, each (x0, x1, y0, y1, (a, b, c), texture); disparity a + b x + c y."""
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float64)
    left = np.zeros((height, width))
    right = np.zeros((height, width))
    gt = np.full((height, width), np.inf, dtype=np.float32)
    left_set = np.zeros((height, width), bool)
    right_set = np.zeros((height, width), bool)
    for x0, x1, y0, y1, (a, b, c), tex in reversed(layers):  # front first
        inside = (xs >= x0) & (xs < x1) & (ys >= y0) & (ys < y1) & ~left_set
        left[inside] = tex.at(xs[inside], ys[inside])
        gt[inside] = (a + b * xs + c * ys)[inside]
        left_set |= inside
        lx = (xs + a + c * ys) / (1 - b)  # left position seen by right pixel xs
        seen = (lx >= x0) & (lx < x1) & (ys >= y0) & (ys < y1) & ~right_set
        right[seen] = tex.at(lx[seen], ys[seen])
        right_set |= seen
    grey = lambda t: np.clip(np.round(128 + 70 * t + rng.normal(0, noise, t.shape)), 0, 255).astype(np.uint8)
    return grey(left), grey(right), gt


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--min-disp", type=float, default=0)
    ap.add_argument("--num-disp", type=float, default=64)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--noise", type=float, default=2.0, help="sensor noise, grey levels (std)")
    args = ap.parse_args()
    import cv2

    rng = np.random.default_rng(args.seed)
    w, h = float(args.width), float(args.height)
    lo, span = args.min_disp + 0.1 * args.num_disp, 0.8 * args.num_disp
    tex = lambda: DotTexture(w + 500, h + 10, rng)
    layers = [
        (-500, w + 500, -10, h + 10, (lo, 0.15 * span / w, 0.25 * span / h), tex()),
        (0.15 * w, 0.55 * w, 0.2 * h, 0.7 * h, (lo + 0.45 * span, -0.1 * span / w, 0.0), tex()),
        (0.5 * w, 0.8 * w, 0.45 * h, 0.9 * h, (lo + 0.75 * span, 0.0, 0.0), tex()),
        (0.65 * w, 0.75 * w, 0.1 * h, 0.3 * h, (lo + span, 0.0, 0.0), tex()),
    ]
    left, right, gt = render(args.width, args.height, layers, rng, args.noise)
    os.makedirs(args.out, exist_ok=True)
    cv2.imwrite(os.path.join(args.out, "left.png"), left)
    cv2.imwrite(os.path.join(args.out, "right.png"), right)
    write_pfm(os.path.join(args.out, "gt.pfm"), gt)
    print(f"{args.out}: {args.width}x{args.height}, disparities {np.nanmin(gt):.1f}..{gt[np.isfinite(gt)].max():.1f}")


if __name__ == "__main__":
    main()
