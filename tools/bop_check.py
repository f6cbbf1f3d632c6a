"""Reads a BOP data set written by `pileseg export bop` back and checks it against the
pileseg data set it came from: depth in millimetres (BOP's `value × depth_scale`) equal to
pileseg's, `mask_visib` equal to pileseg's labels, every amodal `mask` holding its visible
mask, the pixel counts and boxes of `scene_gt_info.json`, and the poses: each model
(`models/obj_NNNNNN.ply`, millimetres) inside the image, posed by `cam_R_m2c`, `cam_t_m2c` and projected by
`cam_K` spans the box of its amodal mask (within 3 pixels: rays are cast through pixel
centres, so a thin tip can project beyond the last pixel it covers).

    pip install numpy
    python tools/bop_check.py --bop BOP_DIR --data PILESEG_DIR

Exits 1 on the first mismatch, naming it; prints a summary line otherwise.
"""

import argparse
import json
import struct
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from onnx_segment import read_png_gray as read_png  # noqa: E402  (numpy and zlib only)


def read_png_gray(path, depths):
    """The pixels of a grayscale PNG of one of `depths` bits."""
    return read_png(path, depths)[0]


def fail(msg):
    print(f"bop_check: {msg}", file=sys.stderr)
    sys.exit(1)


def read_ply(path):
    """Vertices (V, 3) of a binary little-endian PLY with float x, y, z first."""
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").split("\n")
    if "format binary_little_endian 1.0" not in header:
        fail(f"{path}: not binary little-endian")
    n = next(int(line.split()[2]) for line in header if line.startswith("element vertex"))
    return np.frombuffer(data, dtype="<f4", count=3 * n, offset=end).reshape(n, 3).astype(np.float64)


def bbox(mask):
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return [-1, -1, -1, -1]
    return [int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bop", type=Path, required=True)
    ap.add_argument("--data", type=Path, required=True)
    args = ap.parse_args()
    objects = json.loads((args.bop / "pileseg_objects.json").read_text())
    models_info = json.loads((args.bop / "models" / "models_info.json").read_text())
    camera = json.loads((args.bop / "camera.json").read_text())
    images = instances = pose_checked = 0
    worst = 0.0
    for scene in sorted((args.bop / "train_pbr").iterdir()):
        cams = json.loads((scene / "scene_camera.json").read_text())
        gts = json.loads((scene / "scene_gt.json").read_text())
        infos = json.loads((scene / "scene_gt_info.json").read_text())
        for im, gt in gts.items():
            j = int(im)
            cam, info = cams[im], infos[im]
            ours = args.data / objects[str(gt[0]["obj_id"])]["scene"]
            meta = json.loads((ours / "scene.json").read_text())
            depth_mm = read_png_gray(scene / "depth" / f"{j:06d}.png", (16,)).astype(np.float64) * cam["depth_scale"]
            our_mm = read_png_gray(ours / "depth.png", (16,)).astype(np.float64) * meta["depth_scale_mm"]
            if not np.array_equal(depth_mm, our_mm):
                fail(f"{scene.name}/{j}: depth in mm differs from {ours}/depth.png")
            labels = read_png_gray(ours / "labels.png", (16,))
            h, w = labels.shape
            if (camera["width"], camera["height"]) != (w, h) and len(gts) == 1:
                fail("camera.json's size is not the images'")
            k = np.array(cam["cam_K"]).reshape(3, 3)
            for n, (g, inf) in enumerate(zip(gt, info)):
                what = objects[str(g["obj_id"])]
                visib = read_png_gray(scene / "mask_visib" / f"{j:06d}_{n:06d}.png", (8,)) > 0
                amodal = read_png_gray(scene / "mask" / f"{j:06d}_{n:06d}.png", (8,)) > 0
                name = f"{scene.name}/{j:06d}_{n:06d}"
                if not np.array_equal(visib, labels == what["label"]):
                    fail(f"{name}: mask_visib is not label {what['label']} of {ours}/labels.png")
                if np.any(visib & ~amodal):
                    fail(f"{name}: visible pixels outside the amodal mask")
                counts = (int(amodal.sum()), int(visib.sum()), int((amodal & (depth_mm > 0)).sum()))
                if counts != (inf["px_count_all"], inf["px_count_visib"], inf["px_count_valid"]):
                    fail(f"{name}: pixel counts {counts} differ from scene_gt_info.json")
                if bbox(amodal) != inf["bbox_obj"] or bbox(visib) != inf["bbox_visib"]:
                    fail(f"{name}: boxes differ from scene_gt_info.json")
                v = read_ply(args.bop / "models" / f"obj_{g['obj_id']:06d}.ply")
                info_m = models_info[str(g["obj_id"])]
                if abs((v[:, 0].max() - v[:, 0].min()) - info_m["size_x"]) > 1e-2:
                    fail(f"obj_{g['obj_id']:06d}: size_x differs from models_info.json")
                p = v @ np.array(g["cam_R_m2c"]).reshape(3, 3).T + np.array(g["cam_t_m2c"])
                if amodal.sum() >= 50 and np.all(p[:, 2] > 0):
                    uv = (p @ k.T)[:, :2] / p[:, 2:3]
                    (x0, y0), (x1, y1) = uv.min(0), uv.max(0)
                    if x0 < 0 or y0 < 0 or x1 > w - 1 or y1 > h - 1:
                        instances += 1
                        continue  # cut by the image's edge: its box is not the projection's
                    bx, by, bw, bh = inf["bbox_obj"]
                    err = max(abs(x0 - bx), abs(y0 - by), abs(x1 - (bx + bw - 1)), abs(y1 - (by + bh - 1)))
                    worst = max(worst, err)
                    if err > 3.0:
                        fail(f"{name}: the posed model's projection misses its amodal box by {err:.1f} px")
                    pose_checked += 1
                instances += 1
            images += 1
    print(
        f"{images} images, {instances} instances ({pose_checked} poses checked against their masks, "
        f"largest box difference {worst:.2f} px): depth, masks, counts, boxes and poses agree"
    )


if __name__ == "__main__":
    main()
