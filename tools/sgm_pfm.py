"""PFM read/write for the tools (Middlebury convention: bottom-to-top rows, negative
scale = little-endian, inf = invalid), mirroring src/stereo/pfm.rs. A module imported by
tools/sgm_compare.py and tools/sgm_synthetic.py; needs `pip install numpy`."""

import numpy as np


def read_pfm(path):
    with open(path, "rb") as f:
        data = f.read()
    tokens, pos = [], 0
    while len(tokens) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        start = pos
        while not data[pos:pos + 1].isspace():
            pos += 1
        tokens.append(data[start:pos].decode())
    pos += 1
    magic, width, height, scale = tokens[0], int(tokens[1]), int(tokens[2]), float(tokens[3])
    if magic != "Pf":
        raise ValueError(f"{path}: not a single-channel PFM")
    dtype = "<f4" if scale < 0 else ">f4"
    img = np.frombuffer(data[pos:pos + 4 * width * height], dtype=dtype).reshape(height, width)
    return np.flipud(img).astype(np.float32)


def write_pfm(path, img):
    img = np.asarray(img, dtype="<f4")
    with open(path, "wb") as f:
        f.write(f"Pf\n{img.shape[1]} {img.shape[0]}\n-1.0\n".encode())
        f.write(np.flipud(img).tobytes())
