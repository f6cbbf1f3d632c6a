#!/usr/bin/env python3
"""Independent reference for pileseg's evaluation (src/eval), and the generator of
tests/golden/eval_reference.json.

It follows the BSDS500 MATLAB scripts (Arbelaez et al., evaluation_bdry_image.m and
collect_eval_bdry.m) with independent building blocks:
  - thinning: skimage.morphology.thin (Lam-Lee-Suen, as MATLAB bwmorph 'thin', inf);
  - the pixel correspondence: a dense assignment with outlier nodes solved by
    scipy.optimize.linear_sum_assignment (max matched pairs, then min sum rint(100 d));
  - GT contours from labels and mask boundaries: the 3x3 rule as max-filter != min-filter.

Usage: python3 tools/eval_reference.py [OUT_DIR]   (default tests/golden/eval)
(needs `pip install numpy scipy scikit-image`; the Rust tests never need Python)
Writes OUT_DIR/reference.json (settings and expected results) and the input images as PNG
files beside it (OUT_DIR/contours/NAME/pred.png, gt_K.png; thinning/K_in.png, K_out.png;
instances/K/labels.png, proposal_NN.png). The cases come from fixed seeds, so every run
writes the same values.
"""

import os

import json
import sys

import numpy as np
from scipy import ndimage
from scipy.optimize import linear_sum_assignment
from skimage.io import imsave
from skimage.morphology import thin

BIG = 1e7  # cost of leaving a pixel unmatched: above any sum of real pair costs here
FORBID = 1e13  # a pair beyond the tolerance


def thresholds(n):
    return np.linspace(1.0 / (n + 1), 1.0 - 1.0 / (n + 1), n)


def rule3x3(labels):
    """True where the clipped 3x3 window holds two different labels."""
    hi = ndimage.maximum_filter(labels, size=3, mode="nearest")
    lo = ndimage.minimum_filter(labels, size=3, mode="nearest")
    return hi != lo


def correspond(bmap, gt, max_dist_px):
    """Matched flags of bmap's pixels and the number of matched pairs."""
    matched_pred = np.zeros(bmap.shape, bool)
    p = np.argwhere(bmap)
    g = np.argwhere(gt)
    if len(p) == 0 or len(g) == 0:
        return matched_pred, 0
    d2 = ((p[:, None, :] - g[None, :, :]) ** 2).sum(-1).astype(np.float64)
    ok = d2 <= max_dist_px * max_dist_px
    rows = np.flatnonzero(ok.any(1))
    cols = np.flatnonzero(ok.any(0))
    m1, m2 = len(rows), len(cols)
    if m1 == 0:
        return matched_pred, 0
    okk = ok[np.ix_(rows, cols)]
    cost = np.rint(100.0 * np.sqrt(d2[np.ix_(rows, cols)]))
    n = m1 + m2
    c = np.full((n, n), FORBID)
    c[:m1, :m2] = np.where(okk, cost, FORBID)
    c[np.arange(m1), m2 + np.arange(m1)] = BIG  # predicted pixel i left unmatched
    c[m1 + np.arange(m2), np.arange(m2)] = BIG  # GT pixel j left unmatched
    c[m1:, m2:] = 0.0  # outlier to outlier
    r, k = linear_sum_assignment(c)
    real = (r < m1) & (k < m2)
    r, k = r[real], k[real]
    assert okk[r, k].all()
    hit = p[rows[r]]
    matched_pred[hit[:, 0], hit[:, 1]] = True
    return matched_pred, len(r)


def image_counts(pb, gts, n_thresh, max_dist):
    h, w = pb.shape
    max_dist_px = max_dist * np.sqrt(h * h + w * w)
    out = []
    for t in thresholds(n_thresh):
        bmap = thin(pb >= t)
        acc = np.zeros(pb.shape, bool)
        cnt_r = sum_r = 0
        for gt in gts:
            m1, k = correspond(bmap, gt, max_dist_px)
            acc |= m1
            cnt_r += k
            sum_r += int(gt.sum())
        out.append([int(acc.sum()), int(bmap.sum()), cnt_r, sum_r])
    return out


def fmeasure(r, p):
    return 2 * p * r / (p + r + ((p + r) == 0))


def collect(all_counts, n_thresh):
    """ODS, OIS, AP as collect_eval_bdry.m."""
    thresh = thresholds(n_thresh)
    a = np.array(all_counts, dtype=np.float64)  # images x thresholds x 4
    cnt_p, sum_p, cnt_r, sum_r = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    best = np.zeros(4)
    for i in range(a.shape[0]):
        r = cnt_r[i] / (sum_r[i] + (sum_r[i] == 0))
        p = cnt_p[i] / (sum_p[i] + (sum_p[i] == 0))
        f = fmeasure(r, p)
        ff = np.flatnonzero(f == f.max())[-1]
        best += a[i, ff]
    tot = a.sum(0)
    r = tot[:, 2] / (tot[:, 3] + (tot[:, 3] == 0))
    p = tot[:, 0] / (tot[:, 1] + (tot[:, 1] == 0))
    best_t, best_r, best_p, best_f = thresh[0], r[0], p[0], fmeasure(r[0], p[0])
    for i in range(1, len(thresh)):
        for step in range(100):
            d = step / 99.0
            tt = thresh[i] * d + thresh[i - 1] * (1 - d)
            rr = r[i] * d + r[i - 1] * (1 - d)
            pp = p[i] * d + p[i - 1] * (1 - d)
            ff = fmeasure(rr, pp)
            if ff > best_f:
                best_t, best_r, best_p, best_f = tt, rr, pp, ff
    r_max = best[2] / (best[3] + (best[3] == 0))
    p_max = best[0] / (best[1] + (best[1] == 0))
    ru, ind = np.unique(r, return_index=True)
    pu = p[ind]
    if len(ru) > 1:
        ri = np.arange(101) / 100.0
        pi = np.interp(ri, ru, pu, left=np.nan, right=np.nan)
        ap = float(np.nan_to_num(pi, nan=0.0).sum() * 0.01)
    else:
        ap = 0.0
    return {
        "ods": {"threshold": float(best_t), "precision": float(best_p), "recall": float(best_r), "f": float(best_f)},
        "ois": {"precision": float(p_max), "recall": float(r_max), "f": float(fmeasure(r_max, p_max))},
        "ap": ap,
    }


def voronoi_labels(rng, h, w, n, jitter=None):
    seeds = np.stack([rng.uniform(0, h, n), rng.uniform(0, w, n)], 1)
    if jitter is not None:
        seeds = seeds + jitter
    yy, xx = np.mgrid[0:h, 0:w]
    d = (yy[..., None] - seeds[:, 0]) ** 2 + (xx[..., None] - seeds[:, 1]) ** 2
    labels = d.argmin(-1).astype(np.uint16)
    labels[rng.uniform(size=n)[labels] < 0.25] = 0  # some cells are background
    return labels


def soft_prediction(rng, contour, sigma, noise, shift):
    dist = ndimage.distance_transform_edt(~contour)
    pb = np.exp(-(dist**2) / (2 * sigma**2))
    pb = np.roll(pb, shift, axis=(0, 1))
    pb = np.clip(pb * rng.uniform(0.6, 1.0, pb.shape) + noise * rng.uniform(size=pb.shape), 0, 1)
    return pb


def save_png(path, a, bits=8):
    """Binary maps are written 0/255, label maps and predictions as their values."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    if a.dtype == bool:
        a = a.astype(np.uint8) * 255
    imsave(path, a.astype(np.uint16 if bits == 16 else np.uint8), check_contrast=False)
    return os.path.basename(path)


def contour_cases(out):
    cases = []
    specs = [
        # name, seed, h, w, cells, annotators, gt kind, max_dist, thresholds, bits, style
        ("soft_single", 1, 48, 64, 9, 1, "boundary", 0.03, 99, 8, "soft"),
        ("soft_shifted", 2, 48, 64, 7, 1, "boundary", 0.04, 99, 8, "shift"),
        ("noisy_labels", 3, 60, 80, 10, 1, "labels", 0.03, 99, 8, "noisy"),
        ("two_annotators", 4, 48, 64, 8, 2, "boundary", 0.03, 49, 8, "soft"),
        ("three_annotators_labels", 5, 40, 56, 6, 3, "labels", 0.035, 25, 16, "soft"),
        ("binary_prediction", 6, 48, 64, 8, 1, "boundary", 0.03, 99, 8, "binary"),
        ("default_tolerance", 7, 120, 160, 12, 1, "labels", 0.0075, 33, 8, "shift"),
        ("empty_prediction", 8, 32, 40, 5, 1, "boundary", 0.03, 9, 8, "empty"),
        ("empty_gt", 9, 32, 40, 1, 1, "boundary", 0.03, 9, 8, "soft"),
    ]
    for name, seed, h, w, cells, annotators, kind, max_dist, n_thresh, bits, style in specs:
        rng = np.random.default_rng(seed)
        label_maps = [voronoi_labels(rng, h, w, cells)]
        base_rng_state = rng.bit_generator.state
        for _ in range(annotators - 1):
            rng.bit_generator.state = base_rng_state
            label_maps.append(voronoi_labels(np.random.default_rng(seed), h, w, cells, rng.normal(0, 1.5, (cells, 2))))
        if name == "empty_gt":
            label_maps = [np.zeros((h, w), np.uint16)]
        if kind == "labels":
            gts = [thin(rule3x3(lm)) for lm in label_maps]
        else:
            gts = [rule3x3(lm) for lm in label_maps]
        contour0 = rule3x3(label_maps[0]) if name != "empty_gt" else rule3x3(voronoi_labels(rng, h, w, 6))
        if style == "soft":
            pb = soft_prediction(rng, contour0, 1.2, 0.15, (0, 0))
        elif style == "shift":
            pb = soft_prediction(rng, contour0, 1.0, 0.1, (1, -1))
        elif style == "noisy":
            pb = soft_prediction(rng, contour0, 1.5, 0.45, (0, 1))
        elif style == "binary":
            pb = np.roll(contour0, (1, 0), axis=(0, 1)).astype(np.float64)
        else:
            pb = np.zeros((h, w))
        scale = 65535 if bits == 16 else 255
        values = np.rint(pb * scale).astype(np.uint16 if bits == 16 else np.uint8)
        prob = values.astype(np.float64) / scale
        counts = image_counts(prob, gts, n_thresh, max_dist)
        folder = os.path.join(out, "contours", name)
        gt_files = [
            save_png(os.path.join(folder, f"gt_{k}.png"), lm if kind == "labels" else g)
            for k, (lm, g) in enumerate(zip(label_maps, gts))
        ]
        case = {
            "name": name,
            "max_dist": max_dist,
            "thresholds": [repr(float(t)) for t in thresholds(n_thresh)],  # exact decimal strings
            "pred": save_png(os.path.join(folder, "pred.png"), values, bits),
            "gt_kind": kind,
            "gt": gt_files,
            "counts": counts,
            "summary": collect([counts], n_thresh),
        }
        cases.append(case)
        print(f"{name}: ods f {case['summary']['ods']['f']:.4f}", file=sys.stderr)
    return cases


def thinning_cases(out):
    cases = []
    for seed in range(6):
        rng = np.random.default_rng(100 + seed)
        h, w = 40, 48
        blob = ndimage.gaussian_filter(rng.uniform(size=(h, w)), 2.0 + seed % 3)
        image = blob > np.quantile(blob, 0.45 + 0.05 * seed)
        if seed == 5:
            image[:, :] = True  # a full image shrinks to a point or a line
        folder = os.path.join(out, "thinning")
        cases.append({
            "image": save_png(os.path.join(folder, f"{seed}_in.png"), image),
            "thinned": save_png(os.path.join(folder, f"{seed}_out.png"), thin(image)),
        })
    return cases


def instance_cases(out):
    cases = []
    for seed, (h, w, cells, max_dist) in enumerate([(48, 64, 7, 0.03), (60, 80, 9, 0.02)]):
        rng = np.random.default_rng(200 + seed)
        labels = voronoi_labels(rng, h, w, cells)
        ids = [int(v) for v in np.unique(labels) if v != 0]
        proposals = []
        for i in ids:
            mask = labels == i
            if rng.uniform() < 0.8:
                mask = ndimage.binary_dilation(mask, iterations=int(rng.integers(0, 3)))
                mask = np.roll(mask, tuple(rng.integers(-2, 3, 2)), axis=(0, 1))
                proposals.append(mask)
        proposals.append(rng.uniform(size=(h, w)) < 0.3)  # a poor proposal
        proposals.insert(1, proposals[0].copy())  # a tie: the lower index wins
        diag = np.sqrt(h * h + w * w)
        scores = []
        for i in ids:
            g = labels == i
            ious = [(g & p).sum() / max((g | p).sum(), 1) for p in proposals]
            best = int(np.argmax(ious))
            iou = float(ious[best])
            bp = None
            if iou > 0.5:
                pb_ = rule3x3(proposals[best].astype(np.uint8))
                gb = rule3x3(g.astype(np.uint8))
                _, k = correspond(pb_, gb, max_dist * diag)
                bp = k / pb_.sum() if pb_.sum() else 0.0
            scores.append({"label": i, "best_proposal": best, "best_iou": iou, "matched": iou > 0.5, "boundary_precision": bp})
        folder = os.path.join(out, "instances", str(seed))
        cases.append({
            "folder": str(seed),
            "max_dist": max_dist,
            "labels": save_png(os.path.join(folder, "labels.png"), labels, 16),
            "proposals": [save_png(os.path.join(folder, f"proposal_{k:02}.png"), p) for k, p in enumerate(proposals)],
            "scores": scores,
        })
    return cases


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "tests/golden/eval"
    doc = {
        "generator": "tools/eval_reference.py",
        "contours": contour_cases(out),
        "thinning": thinning_cases(out),
        "instances": instance_cases(out),
    }
    with open(os.path.join(out, "reference.json"), "w") as f:
        json.dump(doc, f, indent=None, separators=(",", ":"))
        f.write("\n")


if __name__ == "__main__":
    main()
