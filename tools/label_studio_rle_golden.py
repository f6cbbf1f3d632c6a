"""Golden Label Studio brush RLEs for the tests in src/serve/label_studio.rs, made by
label-studio-converter's own `brush.mask2rle` (the function Label Studio's ML backend
examples use to send a mask back to Label Studio).

Run: python3 tools/label_studio_rle_golden.py
(needs `pip install numpy pillow` and `pip install --no-deps
label-studio-converter==0.0.59`; brush.py itself only imports numpy and Pillow, so the
package's other dependencies are not needed; the Rust tests never need Python). Prints
one JSON object per mask: its name, size and RLE (a list of integers 0-255), after checking
that `brush.decode_rle` gives back the RGBA buffer; the last one encodes a raw RGBA buffer
with `brush.encode_rle`.

The masks are defined by integer formulas that the Rust tests repeat exactly."""
import contextlib
import io
import json

import numpy as np

# The package's __init__ tries to import its converter (pandas, ujson, ...) and prints the
# ModuleNotFoundError when those are missing; brush.py does not need them.
with contextlib.redirect_stdout(io.StringIO()):
    from label_studio_converter import brush


def l_shape(w, h):
    # 5x4: the first column and the last row.
    return [[1 if x == 0 or y == h - 1 else 0 for x in range(w)] for y in range(h)]


def disk(w, h):
    # 17x9: a disk of radius 4 around (8, 4).
    return [[1 if (x - 8) ** 2 + (y - 4) ** 2 <= 16 else 0 for x in range(w)] for y in range(h)]


def zeros(w, h):
    return [[0] * w for _ in range(h)]


def block(w, h):
    # 40x30: a 30x24 block at (5, 3): a first run of 500 values (the 16-bit length field).
    return [[1 if 5 <= x < 35 and 3 <= y < 27 else 0 for x in range(w)] for y in range(h)]


def full(w, h):
    # 130x130, all inside: 67600 equal values, more than one 16-bit run (65536).
    return [[1] * w for _ in range(h)]


cases = []
for name, fn, w, h in [
    ("l_shape", l_shape, 5, 4),
    ("disk", disk, 17, 9),
    ("zeros", zeros, 3, 3),
    ("block", block, 40, 30),
    ("full", full, 130, 130),
]:
    mask01 = np.array(fn(w, h), dtype=np.uint8)
    # As the ML backend examples do: 0/255 in, each value repeated in R, G, B and A.
    rle = brush.mask2rle(mask01 * 255)
    rgba = np.repeat((mask01 * 255).ravel(), 4)
    assert np.array_equal(brush.decode_rle(rle), rgba), name
    cases.append({"name": name, "width": w, "height": h, "rle": [int(v) for v in rle]})

# Any RGBA buffer, not only a mask: single values (the literal form) and short runs.
raw = [10, 10, 20, 30, 30, 30, 255, 0] * 3
rle = brush.encode_rle(np.array(raw))
assert np.array_equal(brush.decode_rle(rle), np.array(raw, dtype=np.uint8))
cases.append({"name": "raw", "rgba": raw, "rle": [int(v) for v in rle]})

for case in cases:
    print(json.dumps(case))
