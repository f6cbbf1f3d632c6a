#!/usr/bin/env python3
"""Writes tests/golden/forest/channels.json: the structured edge forest's 11 channels of a
small analytic depth map, computed independently with NumPy from the definitions of the
original toolbox (convTri with symmetric padding, gradientMag normalised by a radius-4
triangle + 0.01, gradientHist with orientation interpolation over 2x2 or 1x1 blocks, 2x2
means for imResample at 1/2). Read by tests/forest_golden.rs.

Run: python3 tools/forest_channels_golden.py   (needs numpy)
"""
import json
import os

import numpy as np

W, H = 48, 40


def depth_map():
    y, x = np.mgrid[0:H, 0:W].astype(np.float64)
    d = 1.0 - 0.002 * x - 0.001 * y           # a tilted floor
    box = (x >= 10) & (x < 26) & (y >= 8) & (y < 22)
    d[box] = 0.92                             # a box 8 cm up
    r2 = (x - 35.0) ** 2 + (y - 28.0) ** 2
    cyl = r2 < 64.0
    d[cyl] = 0.95 - 0.0004 * (64.0 - r2[cyl])  # a dome
    return d.astype(np.float32)


def conv_tri(img, r):
    if r == 0:
        return img.copy()
    k = np.array([r + 1 - abs(i - r) for i in range(2 * r + 1)], dtype=np.float64) / (r + 1) ** 2
    p = np.pad(img.astype(np.float64), r, mode="symmetric")
    rows = sum(k[i] * p[:, i:i + img.shape[1]] for i in range(2 * r + 1))
    out = sum(k[i] * rows[i:i + img.shape[0], :] for i in range(2 * r + 1))
    return out


def half(img):
    return 0.25 * (img[0::2, 0::2] + img[0::2, 1::2] + img[1::2, 0::2] + img[1::2, 1::2])


def grad_mag(img, norm_rad=4, norm_const=0.01):
    gy, gx = np.gradient(img.astype(np.float64))
    m = np.sqrt(gx * gx + gy * gy)
    o = np.mod(np.arctan2(gy, gx), np.pi)
    m = m / (conv_tri(m, norm_rad) + norm_const)
    return m, o


def grad_hist(m, o, b, n=4):
    h, w = m.shape
    hb, wb = h // b, w // b
    out = np.zeros((n, hb, wb))
    t = o * n / np.pi
    lo = np.floor(t).astype(int)
    frac = t - lo
    lo[lo >= n] = 0
    hi = (lo + 1) % n
    for y in range(hb * b):
        for x in range(wb * b):
            mag = m[y, x] / (b * b)
            out[lo[y, x], y // b, x // b] += mag * (1 - frac[y, x])
            out[hi[y, x], y // b, x // b] += mag * frac[y, x]
    return out


def channels(d):
    ch = [half(d)]
    for scale in (1, 2):
        img = d if scale == 1 else half(d)
        m, o = grad_mag(img)
        hist = grad_hist(m, o, 2 if scale == 1 else 1)
        ch.append(half(m) if scale == 1 else m)
        ch.extend(hist)
    ch = np.stack(ch)
    reg = np.stack([conv_tri(c, 1) for c in ch])
    sim = np.stack([conv_tri(c, 4) for c in ch])
    return reg, sim


def main():
    d = depth_map()
    reg, sim = channels(d)
    out = {
        "width": W, "height": H,
        "depth": [float("%.9g" % v) for v in d.reshape(-1)],
        "reg": [float("%.7g" % v) for v in reg.reshape(-1)],
        "sim": [float("%.7g" % v) for v in sim.reshape(-1)],
    }
    path = os.path.join(os.path.dirname(__file__), "..", "tests", "golden", "forest", "channels.json")
    with open(path, "w") as f:
        json.dump(out, f)
        f.write("\n")
    print("wrote", path, reg.shape)


main()
