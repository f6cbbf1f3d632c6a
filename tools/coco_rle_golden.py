"""Golden COCO RLE encodings for tests/data_coco.rs, made by pycocotools.

Run: python3 tools/coco_rle_golden.py > tests/golden/coco_rle.json
(needs `pip install numpy pycocotools`; the Rust tests never need Python)."""
import json

import numpy as np
from pycocotools import mask as mask_utils

rng = np.random.default_rng(5)
cases = []
for h, w, density in [(1, 1, 1.0), (3, 4, 0.5), (7, 5, 0.3), (16, 20, 0.7), (40, 33, 0.02), (64, 48, 0.95)]:
    mask = (rng.random((h, w)) < density).astype(np.uint8)
    # Also a blob, so long runs (multi-character counts) are covered.
    if h >= 16:
        mask[h // 4 : 3 * h // 4, w // 5 : 4 * w // 5] = 1
    rle = mask_utils.encode(np.asfortranarray(mask))
    cases.append(
        {
            "height": h,
            "width": w,
            "mask_row_major": mask.flatten().tolist(),
            "counts": rle["counts"].decode("ascii"),
            "area": int(mask_utils.area(rle)),
            "bbox": [float(v) for v in mask_utils.toBbox(rle)],
        }
    )
print(json.dumps(cases))
