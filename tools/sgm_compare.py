#!/usr/bin/env python3
"""Compare `pileseg stereo` with OpenCV's StereoSGBM on a stereo pair with ground truth.

A pair is a folder holding left.png, right.png and gt.pfm (disparity, inf = unknown), e.g.
one made by tools/sgm_synthetic.py, or the word `motorcycle` for the Middlebury pair that
scikit-image ships (written to a folder first). Scores: bad-2.0 over all ground-truth
pixels with invalid counted as bad, bad-2.0 among matched pixels, density; times: median
wall time of OpenCV's compute() (2 threads) and of the whole pileseg process.

    python3 tools/sgm_compare.py motorcycle --num-disp 64

Needs `pip install numpy opencv-python`, and scikit-image for the `motorcycle` pair.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sgm_pfm import read_pfm, write_pfm  # noqa: E402


def load_pair(name, folder):
    import cv2

    if name == "motorcycle":
        import skimage.data

        left, right, disp = skimage.data.stereo_motorcycle()
        os.makedirs(folder, exist_ok=True)
        cv2.imwrite(os.path.join(folder, "left.png"), cv2.cvtColor(left, cv2.COLOR_RGB2GRAY))
        cv2.imwrite(os.path.join(folder, "right.png"), cv2.cvtColor(right, cv2.COLOR_RGB2GRAY))
        disp = np.where(np.isfinite(disp), disp, np.inf).astype(np.float32)
        write_pfm(os.path.join(folder, "gt.pfm"), disp)
        return folder
    return name


def score(disp, gt):
    known = np.isfinite(gt)
    valid = np.isfinite(disp) & known
    bad = np.zeros_like(known)
    bad[valid] = np.abs(disp[valid] - gt[valid]) > 2.0
    return {
        "bad2_all": float((bad | ~valid)[known].mean()),
        "bad2_matched": float(bad[valid].mean()) if valid.any() else float("nan"),
        "density": float(valid[known].mean()),
    }


def opencv_sgbm(left, right, min_disp, num_disp, runs):
    import cv2

    cv2.setNumThreads(2)
    block = 5
    matcher = cv2.StereoSGBM_create(
        minDisparity=min_disp, numDisparities=num_disp, blockSize=block, P1=8 * block * block,
        P2=32 * block * block, disp12MaxDiff=1, uniquenessRatio=10, speckleWindowSize=100,
        speckleRange=32, mode=cv2.STEREO_SGBM_MODE_HH)
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        raw = matcher.compute(left, right)
        times.append(time.perf_counter() - t)
    disp = raw.astype(np.float32) / 16.0
    disp[raw < (min_disp - 1) * 16 + 16] = np.inf
    return disp, float(np.median(times))


def pileseg(binary, folder, min_disp, num_disp, runs):
    out = os.path.join(folder, "pileseg.pfm")
    cmd = [binary, "--threads", "2", "--quiet", "stereo", "--left", os.path.join(folder, "left.png"),
           "--right", os.path.join(folder, "right.png"), "--num-disp", str(num_disp),
           "--min-disp", str(min_disp), "--out", out]
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        subprocess.run(cmd, check=True)
        times.append(time.perf_counter() - t)
    return read_pfm(out), float(np.median(times))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pair", help="folder with left.png, right.png, gt.pfm, or 'motorcycle'")
    ap.add_argument("--num-disp", type=int, default=64)
    ap.add_argument("--min-disp", type=int, default=0)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--pileseg", default="target/release/pileseg")
    ap.add_argument("--no-opencv", action="store_true")
    args = ap.parse_args()
    import cv2

    folder = load_pair(args.pair, os.path.join(tempfile.gettempdir(), "pileseg-sgm-" + args.pair))
    left = cv2.imread(os.path.join(folder, "left.png"), cv2.IMREAD_GRAYSCALE)
    right = cv2.imread(os.path.join(folder, "right.png"), cv2.IMREAD_GRAYSCALE)
    gt = read_pfm(os.path.join(folder, "gt.pfm"))
    print(f"pair {args.pair}: {left.shape[1]}x{left.shape[0]}, disparities [{args.min_disp}, "
          f"{args.min_disp + args.num_disp}), GT density {np.isfinite(gt).mean():.3f}")
    rows = []
    if not args.no_opencv:
        disp, t = opencv_sgbm(left, right, args.min_disp, args.num_disp, args.runs)
        rows.append(("opencv SGBM HH (compute only)", score(disp, gt), t))
    disp, t = pileseg(args.pileseg, folder, args.min_disp, args.num_disp, args.runs)
    rows.append(("pileseg stereo (whole process)", score(disp, gt), t))
    for name, s, t in rows:
        print(f"{name:32s} bad2_all {100 * s['bad2_all']:5.1f}%  bad2_matched {100 * s['bad2_matched']:5.1f}%  "
              f"density {100 * s['density']:5.1f}%  median {1000 * t:6.1f} ms")


if __name__ == "__main__":
    main()
