"""Segments the object clicked on a depth map with an exported FCN-DOL network
(`pileseg export onnx`), doing the pre- and post-processing of `pileseg segment` in Python,
so that it gives the same mask.

    pip install numpy onnxruntime
    python tools/onnx_segment.py --model M.onnx --depth D.png --click X,Y --out mask.png

Needs the pip packages `numpy` and `onnxruntime`, nothing else (PNG files are read and
written here with the standard library's zlib). The model's configuration (working size,
click encoding, pixel_mm) is read from the ONNX metadata key `pileseg.config`.

Flags as `pileseg segment`: `--click X,Y` and `--neg-click X,Y` (repeatable, taken in
command-line order), `--prev-mask`, `--exclude`, `--camera` (default: `camera.json`, else
`scene.json` beside the depth, else BOP's `../scene_camera.json` for `depth/<id>.png`),
`--depth-scale-mm` (default: the camera file's, else 1), `--allow-lossy`, `--threshold`
(0.8), `--views` (1, 2, 4), `--phases` (auto, 1, 4), `--zoom-in` (1.25, for corrective
queries with a previous mask) and `--overlay`.

Depth: a 16-bit grayscale PNG (8-bit grayscale with --allow-lossy) or a PFM in metres.
PNGs must be non-interlaced 8- or 16-bit grayscale (filters 0-4); any other layout is an
error. Masks (`--prev-mask`, `--exclude`) are 8- or 16-bit grayscale PNGs, nonzero inside.

Each function names the Rust function it ports; the float operations keep Rust's types
(f32 or f64) and order, so the only expected difference from `pileseg segment` is the
network's own arithmetic (ONNX Runtime's kernels against pileseg's).
"""

import argparse
import json
import math
import os
import re
import struct
import sys
import zlib
from fractions import Fraction

import numpy as np

F32 = np.float32

# src/model/segment.rs
DEFAULT_THRESHOLD = 0.8
DEFAULT_ZOOM_IN = 1.25
MAX_ZOOM_IN = 4.0
ZOOM_EXPANSION = 1.4
VIEWS = [(False, False), (True, False), (False, True), (True, True)]
# src/model/window.rs
DEPTH_PROBE_RADIUS = 2
SCALE_RANGE = (0.125, 32.0)
# src/model/phases.rs
ONE = [(0, 0)]
FOUR = [(-1, -1), (1, -1), (-1, 1), (1, 1)]
# src/model/config.rs
DISK_RADIUS_FRACTION = F32(0.1)
CLICK_DISK_RADIUS_PX = F32(5.0)
CHANNELS = {"translated": 5, "disk": 3, "clicks": 7}
# src/data/depth_input.rs, src/data/camera_file.rs
DEFAULT_DEPTH_SCALE_MM = 1.0
MAX_DEPTH_M = 100.0
MAX_IMAGE_SIDE = 16384
CAMERA_JSON = "camera.json"
SCENE_JSON = "scene.json"
BOP_SCENE_CAMERA_JSON = "scene_camera.json"
OUR_FIELDS = ["fx", "fy", "cx", "cy", "width", "height", "depth_scale_mm"]
F32_MIN_POSITIVE = F32(np.finfo(np.float32).tiny)

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class PilesegError(Exception):
    """An error `pileseg` reports; `usage` ones exit with 2 (src/cli/mod.rs `is_usage`)."""

    def __init__(self, msg, usage=False):
        super().__init__(msg)
        self.usage = usage


def invalid(what, msg):
    """Error::invalid: `invalid WHAT: MSG`."""
    return PilesegError(f"invalid {what}: {msg}", usage=what.startswith("--"))


def format_error(path, msg):
    """Error::format: `PATH: MSG`."""
    return PilesegError(f"{path}: {msg}")


# ----------------------------------------------------------------------------- PNG files


def png_header(data, name):
    """io::png::png_header: (width, height, bit depth, colour type, interlace) of PNG bytes."""
    if len(data) < 29:
        raise format_error(name, "not a PNG (too short for a header)")
    if data[:8] != PNG_SIGNATURE or data[12:16] != b"IHDR":
        raise format_error(name, "not a PNG (no PNG signature and IHDR header)")
    width, height, bit_depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", data[16:29])
    return width, height, bit_depth, colour, interlace


def describe_png(bit_depth, colour):
    """PngHeader::describe, roughly: the layout of a PNG in words."""
    names = {0: "grayscale", 2: "RGB", 3: "palette", 4: "grayscale+alpha", 6: "RGBA"}
    return f"{bit_depth}-bit {names.get(colour, f'colour type {colour}')}"


def unfilter_rows(raw, width, height, bpp):
    """The PNG scanline filters 0-4 undone (the image crate's png decoder): rows of bytes."""
    stride = width * bpp
    if len(raw) < height * (stride + 1):
        raise ValueError(f"image data too short: {len(raw)} bytes for {height} rows of {stride + 1}")
    out = np.zeros((height, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.uint8)
    for y in range(height):
        start = y * (stride + 1)
        ftype = raw[start]
        line = np.frombuffer(raw, dtype=np.uint8, count=stride, offset=start + 1)
        if ftype == 0:
            cur = line.copy()
        elif ftype == 1:  # Sub: a running sum, modulo 256, of every bpp-th byte
            cur = np.cumsum(line.reshape(width, bpp), axis=0, dtype=np.uint8).reshape(stride)
        elif ftype == 2:  # Up
            cur = line + prev
        elif ftype in (3, 4):
            cur = bytearray(line.tobytes())
            up = prev.tobytes()
            for i in range(stride):
                a = cur[i - bpp] if i >= bpp else 0
                b = up[i]
                if ftype == 3:  # Average
                    cur[i] = (cur[i] + ((a + b) >> 1)) & 0xFF
                else:  # Paeth
                    c = up[i - bpp] if i >= bpp else 0
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if (pa <= pb and pa <= pc) else (b if pb <= pc else c)
                    cur[i] = (cur[i] + pred) & 0xFF
            cur = np.frombuffer(bytes(cur), dtype=np.uint8)
        else:
            raise ValueError(f"unknown PNG filter type {ftype} in row {y}")
        out[y] = cur
        prev = out[y]
    return out


def read_png_gray(path, allowed_depths=(8, 16)):
    """io::png::decode_gray16 / decode_gray8 for grayscale PNGs: (array, bit depth)."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise PilesegError(f"{path}: {e.strerror or e}")
    width, height, bit_depth, colour, interlace = png_header(data, path)
    if colour != 0 or bit_depth not in allowed_depths:
        raise format_error(
            path,
            f"{describe_png(bit_depth, colour)} PNG: this port reads only "
            + " or ".join(f"{d}-bit" for d in allowed_depths)
            + " grayscale PNGs",
        )
    if interlace != 0:
        raise format_error(path, "interlaced (Adam7) PNG: this port reads only non-interlaced PNGs")
    if width == 0 or height == 0:
        raise format_error(path, f"{width}x{height} PNG: an image has at least one pixel")
    idat, pos = [], 8
    while pos + 8 <= len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + length]
        if len(body) != length:
            raise format_error(path, f"truncated PNG chunk {kind!r}")
        if kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
        pos += 12 + length
    try:
        raw = zlib.decompress(b"".join(idat))
        rows = unfilter_rows(raw, width, height, 2 if bit_depth == 16 else 1)
    except (zlib.error, ValueError) as e:
        raise format_error(path, f"bad PNG data: {e}")
    if bit_depth == 16:
        return rows.view(">u2").astype(np.uint16).reshape(height, width), 16
    return rows.reshape(height, width), 8


def png_chunk(kind, body):
    """One PNG chunk: length, type, body and CRC."""
    return (
        struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    )


def write_png(path, pixels):
    """io::write_gray8 / write_rgb8: an 8-bit grayscale (H×W) or RGB (H×W×3) PNG, atomically."""
    pixels = np.ascontiguousarray(pixels, dtype=np.uint8)
    height, width = pixels.shape[:2]
    colour = 2 if pixels.ndim == 3 else 0
    rows = pixels.reshape(height, -1)
    raw = np.concatenate([np.zeros((height, 1), dtype=np.uint8), rows], axis=1).tobytes()
    ihdr = struct.pack(">IIBBBBB", width, height, 8, colour, 0, 0, 0)
    data = PNG_SIGNATURE + png_chunk(b"IHDR", ihdr) + png_chunk(b"IDAT", zlib.compress(raw, 6))
    data += png_chunk(b"IEND", b"")
    tmp = f"{path}.tmp{os.getpid()}"
    try:
        with open(tmp, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except OSError as e:
        raise PilesegError(f"{path}: {e.strerror or e}")


# ----------------------------------------------------------------------------- depth maps


def decode_depth(codes, depth_scale_mm):
    """data::depth_code::decode_depth: 16-bit codes to metres (f32), code 0 → inf."""
    metres = (codes.astype(np.float64) * depth_scale_mm / 1000.0).astype(np.float32)
    return np.where(codes == 0, np.float32(np.inf), metres)


def check_scale(depth_scale_mm):
    """data::depth_input::check_scale: the depth scale is finite and > 0."""
    if not (math.isfinite(depth_scale_mm) and depth_scale_mm > 0.0):
        raise invalid(
            "--depth-scale-mm",
            f"{depth_scale_mm} must be finite and > 0 (millimetres per unit of the depth PNG)",
        )


def read_pfm(path):
    """stereo::pfm::read_pfm / decode_pfm: a single-channel PFM, rows stored bottom to top."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise PilesegError(f"{path}: {e.strerror or e}")
    space = b" \t\n\x0c\r"
    pos = 0

    def token():
        nonlocal pos
        start = pos
        while start < len(data) and data[start] in space:
            start += 1
        end = start
        while end < len(data) and data[end] not in space:
            end += 1
        if start >= len(data) or end >= len(data):
            raise format_error(path, "header ends early")
        pos = end
        return data[start:end].decode("utf-8", "replace")

    magic = token()
    if magic == "PF":
        raise format_error(path, "colour PFM (PF); only single-channel Pf is supported")
    if magic != "Pf":
        raise format_error(path, f"not a PFM file (magic {magic!r})")
    sizes = []
    for _ in range(2):
        t = token()
        if parse_u64(t) is None:
            raise format_error(path, f"bad size {t!r} in the header")
        sizes.append(parse_u64(t))
    width, height = sizes
    scale_text = token()
    try:
        scale = parse_f32(scale_text)
    except ValueError:
        raise format_error(path, f"bad scale {scale_text!r} in the header")
    if scale == 0.0 or not np.isfinite(scale):
        raise format_error(path, f"bad scale {scale_text!r} in the header")
    body = data[pos + 1 :]
    if len(body) != width * height * 4:
        raise format_error(
            path, f"{width}x{height} needs {width * height * 4} data bytes, the file has {len(body)}"
        )
    values = np.frombuffer(body, dtype="<f4" if scale < 0 else ">f4").astype(np.float32)
    return values.reshape(height, width)[::-1].copy()


def read_pfm_depth(path):
    """data::depth_input::read_pfm_depth: PFM depth in metres, non-finite or ≤ 0 → inf."""
    if os.path.basename(path) == "disparity.pfm":
        raise format_error(
            path,
            "a scene folder's disparity.pfm is disparity in pixels, not depth in metres: use its depth.png",
        )
    raw = read_pfm(path)
    depth = np.where(np.isfinite(raw) & (raw > 0), raw, np.float32(np.inf)).astype(np.float32)
    far = np.flatnonzero(np.isfinite(depth) & (depth.astype(np.float64) > MAX_DEPTH_M))
    if far.size:
        y, x = divmod(int(far[0]), depth.shape[1])
        raise format_error(
            path,
            f"{depth[y, x]} m at pixel ({x}, {y}) is beyond {MAX_DEPTH_M} m: a PFM depth must be in metres",
        )
    return depth


def read_depth_m(path, depth_scale_mm, allow_lossy):
    """data::depth_input::read_depth_m: a depth PNG or PFM as metres (f32, inf = invalid)."""
    check_scale(depth_scale_mm)
    if path.lower().endswith(".pfm"):
        return read_pfm_depth(path)
    return decode_depth_png(path, depth_scale_mm, allow_lossy)


def decode_depth_png(path, depth_scale_mm, allow_lossy):
    """data::depth_input::decode_depth_png: 16-bit gray (8-bit gray with allow_lossy) → metres."""
    try:
        with open(path, "rb") as f:
            head = f.read(29)
    except OSError as e:
        raise PilesegError(f"{path}: {e.strerror or e}")
    _, _, bit_depth, colour, _ = png_header(head, path)
    if not (colour == 0 and bit_depth == 16):
        if not allow_lossy:
            raise format_error(
                path,
                f"{describe_png(bit_depth, colour)} PNG: depth must be 16-bit grayscale; "
                "pass allow_lossy to take its luma",
            )
        if not (colour == 0 and bit_depth == 8):
            raise format_error(
                path,
                f"{describe_png(bit_depth, colour)} PNG: this port takes only 8-bit grayscale as lossy depth",
            )
    codes, _ = read_png_gray(path)
    codes = codes.astype(np.uint16)
    far = int(codes.max()) if codes.size else 0
    far_m = far * depth_scale_mm / 1000.0
    if far_m > MAX_DEPTH_M:
        raise format_error(
            path,
            f"value {far} × {depth_scale_mm} mm is {far_m:.1f} m, beyond {MAX_DEPTH_M} m: check --depth-scale-mm",
        )
    return decode_depth(codes, depth_scale_mm)


def resolve_depth_scale(flag, camera):
    """data::depth_input::resolve_depth_scale: the flag, else the camera file's, else 1 mm."""
    if flag is not None:
        return flag
    if camera is not None and camera["depth_scale_mm"] is not None:
        return camera["depth_scale_mm"]
    return DEFAULT_DEPTH_SCALE_MM


def read_mask(path, size, what):
    """cli::segment::read_mask: a mask PNG of the depth's size (16-bit read as the image crate's luma8)."""
    m, bits = read_png_gray(path)
    if bits == 16:
        # image's u16 → u8 conversion: round(v / 257)
        m = ((m.astype(np.uint32) + 128) // 257).astype(np.uint8)
    if (m.shape[1], m.shape[0]) != size:
        raise format_error(
            path, f"{what} is {m.shape[1]}x{m.shape[0]} but the depth map is {size[0]}x{size[1]}"
        )
    return m


# ----------------------------------------------------------------------------- camera files


def json_kind(v):
    """camera_file::kind: what a JSON value is, for messages."""
    if v is None:
        return "null"
    if isinstance(v, bool):
        return f"a boolean ({str(v).lower()})"
    if isinstance(v, (int, float)):
        return f"a number ({v})"
    if isinstance(v, str):
        return f'a string ("{v}")'
    if isinstance(v, list):
        return "an array"
    return "an object"


def is_number(v):
    """Whether a parsed JSON value is a number (serde_json's Value::Number)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def parse_u64(s):
    """Rust's `str::parse::<u64>`: optional `+` then decimal digits, else None."""
    if re.fullmatch(r"\+?[0-9]+", s) and int(s) < 2**64:
        return int(s)
    return None


class Fields:
    """camera_file::Fields: one JSON object of a camera file, with its path for messages."""

    def __init__(self, path, prefix, mapping):
        self.path, self.prefix, self.map = path, prefix, mapping

    def name(self, key):
        """Fields::name."""
        return f"{self.prefix}{key}"

    def err(self, key, msg):
        """Fields::err."""
        return format_error(self.path, f"field `{self.name(key)}` {msg}")

    def object(self, key):
        """Fields::object."""
        v = self.map.get(key, ...)
        if isinstance(v, dict):
            return Fields(self.path, f"{self.name(key)}.", v)
        if v is ...:
            raise self.err(key, "is missing")
        raise self.err(key, f"must be an object, not {json_kind(v)}")

    def number(self, key):
        """Fields::number."""
        v = self.opt_number(key)
        if v is None:
            raise self.err(key, "is missing")
        return v

    def opt_number(self, key):
        """Fields::opt_number."""
        v = self.map.get(key)
        if v is None:
            return None
        if is_number(v):
            return float(v)
        raise self.err(key, f"must be a number, not {json_kind(v)}")

    def side(self, key):
        """Fields::side."""
        v = self.number(key)
        if not math.isfinite(v) or v != math.floor(v) or v < 0.0:
            raise self.err(key, f"is {v}; it must be a whole number of pixels")
        side = int(v)
        msg = check_side(side)
        if msg:
            raise self.err(key, msg)
        return side

    def intrinsics(self):
        """Fields::intrinsics."""
        fx, fy, cx, cy = self.number("fx"), self.number("fy"), self.number("cx"), self.number("cy")
        k = dict(fx=fx, fy=fy, cx=cx, cy=cy, width=self.side("width"), height=self.side("height"))
        msg = check_intrinsics(k, lambda f: f"`{self.name(f)}`")
        if msg:
            raise format_error(self.path, msg)
        return k

    def check_scale(self, key, scale):
        """Fields::check_scale."""
        if scale is not None:
            msg = check_depth_scale(scale)
            if msg:
                raise self.err(key, msg)


def check_side(side):
    """camera_file::check_side: the message if `side` is not in 1..=MAX_IMAGE_SIDE."""
    if 1 <= side <= MAX_IMAGE_SIDE:
        return None
    return f"is {side}; an image side must be in 1..={MAX_IMAGE_SIDE} pixels"


def check_depth_scale(scale):
    """camera_file::check_depth_scale: the message unless the scale is finite and > 0."""
    if math.isfinite(scale) and scale > 0.0:
        return None
    return f"is {scale}; millimetres per depth unit must be finite and > 0"


def check_intrinsics(k, name):
    """camera_file::check_intrinsics: the message unless focal lengths and principal point are sane."""
    for f in ("fx", "fy"):
        v = k[f]
        if not (math.isfinite(v) and v > 0.0):
            return f"field {name(f)} is {v}; a focal length must be finite and > 0 pixels"
    for f, v, side, axis in (("cx", k["cx"], k["width"], "wide"), ("cy", k["cy"], k["height"], "high")):
        margin = side / 4.0
        if not (math.isfinite(v) and -0.5 - margin <= v <= side - 0.5 + margin):
            return (
                f"field {name(f)} is {v}; the principal point must lie in (or near) the image, "
                f"{side} pixels {axis}"
            )
    return None


def reject_constant(name):
    """serde_json takes no NaN or Infinity: raise as a JSON syntax error."""
    raise json.JSONDecodeError(f"{name} is not JSON", name, 0)


def parse_camera(text, path, image_id=None, image_size=None):
    """camera_file::parse: camera-file text of any of the four layouts → {intrinsics, depth_scale_mm}."""
    try:
        value = json.loads(text, parse_constant=reject_constant)
    except json.JSONDecodeError as e:
        raise PilesegError(f"{path}:{e.lineno}: not valid JSON: {e.msg}")
    if not isinstance(value, dict):
        raise format_error(path, f"a camera file is a JSON object, not {json_kind(value)}")
    top = Fields(path, "", value)
    if "intrinsics" in top.map:
        return parse_scene(top)
    if any(f in top.map for f in OUR_FIELDS + ["depth_scale"]):
        return parse_flat(top)
    if any(isinstance(v, dict) and "cam_K" in v for v in top.map.values()):
        return parse_bop_scene(top, image_id, image_size)
    raise format_error(
        path,
        "not a camera file: it has no fx, fy, cx, cy, width, height (camera.json), no `intrinsics` "
        "(scene.json) and no per-image `cam_K` (BOP scene_camera.json)",
    )


def parse_flat(top):
    """camera_file::parse_flat: ours or BOP's camera.json."""
    if "depth_scale" not in top.map:
        extra = [k for k in sorted(top.map) if k not in OUR_FIELDS]
        if extra:
            raise top.err(extra[0], f"is not a camera.json field (they are {', '.join(OUR_FIELDS)})")
    intrinsics = top.intrinsics()
    ours, theirs = top.opt_number("depth_scale_mm"), top.opt_number("depth_scale")
    if ours is not None and theirs is not None and ours != theirs:
        raise top.err("depth_scale_mm", f"is {ours} but BOP's `depth_scale` is {theirs}: keep one")
    field, scale = ("depth_scale_mm", ours) if ours is not None else ("depth_scale", theirs)
    top.check_scale(field, scale)
    return {"intrinsics": intrinsics, "depth_scale_mm": scale}


def parse_scene(top):
    """camera_file::parse_scene: a scene folder's scene.json."""
    intrinsics = top.object("intrinsics").intrinsics()
    scale = top.opt_number("depth_scale_mm")
    top.check_scale("depth_scale_mm", scale)
    return {"intrinsics": intrinsics, "depth_scale_mm": scale}


def parse_bop_scene(top, image_id, image_size):
    """camera_file::parse_bop_scene: a BOP scene_camera.json at image `image_id` (smallest if None)."""
    ids = sorted((parse_u64(k), k) for k in top.map if parse_u64(k) is not None)
    if image_id is not None:
        found = [k for i, k in ids if i == image_id]
        if not found:
            rng = f" (its ids run from {ids[0][0]} to {ids[-1][0]})" if ids else ""
            raise format_error(top.path, f"has no image {image_id}{rng}")
        key = sorted(found)[0]
    else:
        key = ids[0][1] if ids else sorted(top.map)[0]
    entry = top.object(key)
    field = entry.name("cam_K")
    shape = "must be the 9 numbers [fx, 0, cx, 0, fy, cy, 0, 0, 1]"
    a = entry.map.get("cam_K", ...)
    if not (isinstance(a, list) and len(a) == 9):
        found = "missing" if a is ... else json_kind(a)
        raise format_error(top.path, f"field `{field}` {shape}, not {found}")
    k = [float(v) for v in a if is_number(v)]
    if len(k) != 9:
        raise format_error(top.path, f"field `{field}` {shape}; some are not numbers")
    off = next((i for i in (1, 3, 6, 7) if abs(k[i]) > 1e-9), None)
    if off is None and k[8] != 1.0:
        off = 8
    if off is not None:
        raise format_error(
            top.path, f"field `{field}` {shape}: element {off} is {k[off]} (skew is not supported)"
        )
    if image_size is None:
        raise format_error(
            top.path, "a BOP scene_camera.json gives no image size: read it with the depth map's size"
        )
    width, height = image_size
    for what, side in (("width", width), ("height", height)):
        msg = check_side(side)
        if msg:
            raise invalid(f"image {what}", msg)
    intrinsics = dict(fx=k[0], fy=k[4], cx=k[2], cy=k[5], width=width, height=height)
    index = {"fx": 0, "cx": 2, "fy": 4, "cy": 5}
    msg = check_intrinsics(intrinsics, lambda f: f"`{field}` (element {index[f]}, {f})")
    if msg:
        raise format_error(top.path, msg)
    scale = entry.opt_number("depth_scale")
    entry.check_scale("depth_scale", scale)
    return {"intrinsics": intrinsics, "depth_scale_mm": scale}


def camera_file_read(path, image_id=None, image_size=None):
    """CameraFile::read / read_with: a camera file of any layout."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as e:
        raise PilesegError(f"{path}: {getattr(e, 'strerror', None) or e}")
    return parse_camera(text, path, image_id, image_size)


def camera_file_next_to(depth_path):
    """CameraFile::next_to: (path, camera) of the camera.json, scene.json or BOP file beside the depth."""
    folder = os.path.dirname(depth_path) or "."
    for name in (CAMERA_JSON, SCENE_JSON):
        path = os.path.join(folder, name)
        if os.path.isfile(path):
            return path, camera_file_read(path)
    if os.path.basename(os.path.normpath(folder)) != "depth" or os.path.dirname(depth_path) == "":
        return None
    path = os.path.join(os.path.dirname(os.path.normpath(folder)), BOP_SCENE_CAMERA_JSON)
    if not os.path.isfile(path):
        return None
    stem = os.path.splitext(os.path.basename(depth_path))[0]
    image_id = parse_u64(stem)
    if image_id is None:
        raise format_error(
            depth_path, f"beside {path} the depth file's name must be its image id, e.g. 000042.png"
        )
    with open(depth_path, "rb") as f:
        width, height, _, _, _ = png_header(f.read(29), depth_path)
    return path, camera_file_read(path, image_id, (width, height))


def check_matches(camera, width, height):
    """CameraFile::check_matches: the depth map has the camera's image size."""
    cw, ch = camera["intrinsics"]["width"], camera["intrinsics"]["height"]
    if (width, height) == (cw, ch):
        return
    hint = ""
    if width > 0 and cw > 0 and cw * height == ch * width:
        if cw % width == 0:
            f = f"1/{cw // width}"
        elif width % cw == 0:
            f = f"{width // cw}"
        else:
            f = f"{width}/{cw}"
        hint = (
            f" (the camera's image resized by {f}: give a camera file for the resized frames, "
            "whose fx, fy, cx, cy scale with the image)"
        )
    raise invalid(
        "depth map size",
        f"the depth map is {width}x{height} but the camera file is for {cw}x{ch} images{hint}",
    )


# ----------------------------------------------------------------------------- encoding


def is_valid_depth(d):
    """encode::is_valid_depth: finite and positive (elementwise)."""
    return np.isfinite(d) & (d > 0)


def to_working(click, size, working):
    """encode::to_working: the working pixel of an input pixel (integer arithmetic)."""
    return (
        min(click[0] * working[0] // size[0], working[0] - 1),
        min(click[1] * working[1] // size[1], working[1] - 1),
    )


def centre_shift(click, width, height):
    """encode::centre_shift: the shift putting `click` at the centre."""
    return click[0] - width // 2, click[1] - height // 2


def translate(src, shift, fill):
    """encode::translate: out(x, y) = src(x + dx, y + dy), `fill` outside."""
    h, w = src.shape
    dx, dy = shift
    out = np.full((h, w), fill, dtype=np.float32)
    ys, xs = slice(max(0, -dy), min(h, h - dy)), slice(max(0, -dx), min(w, w - dx))
    if ys.start < ys.stop and xs.start < xs.stop:
        out[ys, xs] = src[ys.start + dy : ys.stop + dy, xs.start + dx : xs.stop + dx]
    return out


def robust_stats(depth):
    """encode::robust_stats: median and robust scale (f32) of the valid depths, or None."""
    v = depth[is_valid_depth(depth)]
    if v.size == 0:
        return None
    mid = v.size // 2
    median = np.partition(v, mid)[mid]
    dev = np.abs(v - median)
    mad = np.partition(dev, mid)[mid]
    scale = max(max(F32(1.4826) * mad, F32(1e-6) * abs(median)), F32_MIN_POSITIVE)
    return F32(median), F32(scale)


def distance_map(size, centre):
    """encode::distance_map: max(0, 1 − |p − centre| / r), r a tenth of the diagonal (f32)."""
    w, h = size
    r = DISK_RADIUS_FRACTION * np.sqrt(F32(w * w + h * h))
    xs = np.arange(w, dtype=np.float32) - F32(centre[0])
    ys = np.arange(h, dtype=np.float32) - F32(centre[1])
    d = np.sqrt(ys[:, None] * ys[:, None] + xs[None, :] * xs[None, :])
    return np.maximum(F32(1.0) - d / r, F32(0.0))


def disk(size, centre, out):
    """encode::disk: sets to 1 the pixels within CLICK_DISK_RADIUS_PX of `centre`."""
    w, h = size
    r = CLICK_DISK_RADIUS_PX
    reach = int(r)
    cx, cy = centre
    for y in range(max(cy - reach, 0), min(cy + reach + 1, h)):
        for x in range(max(cx - reach, 0), min(cx + reach + 1, w)):
            d2 = (F32(x) - F32(cx)) ** 2 + (F32(y) - F32(cy)) ** 2
            if d2 <= r * r:
                out[y, x] = 1.0


def encode_input(depth, size, click, encoding):
    """encode::encode_input: the [C, H, W] input of a working-resolution depth and one click."""
    w, h = size
    median, scale = robust_stats(depth) or (F32(0.0), F32(1.0))
    valid = is_valid_depth(depth)
    with np.errstate(invalid="ignore"):
        norm = np.clip((median - depth) / scale, F32(-4.0), F32(4.0))
    plane0 = np.where(valid, norm, F32(0.0)).astype(np.float32)
    plane1 = valid.astype(np.float32)
    if encoding == "translated":
        shift = centre_shift(click, w, h)
        planes = [plane0, plane1, translate(plane0, shift, 0.0), translate(plane1, shift, 0.0)]
        planes.append(distance_map(size, (w // 2, h // 2)))
    elif encoding == "disk":
        planes = [plane0, plane1, distance_map(size, click)]
    else:
        planes = [plane0, plane1, distance_map(size, click)] + list(encode_corrections([], None, None, size))
    return np.stack(planes).astype(np.float32)


def encode_clicks(depth, size, clicks, prev, exclude):
    """encode::encode_clicks: the 7-channel input of clicks (x, y, positive), previous mask and exclusion."""
    first = next((i for i, c in enumerate(clicks) if c[2]), None)
    anchor = (clicks[first][0], clicks[first][1]) if first is not None else (0, 0)
    head = encode_input(depth, size, anchor, "disk")
    if first is None:
        head[2] = 0.0
    others = [c for i, c in enumerate(clicks) if i != first]
    return np.concatenate([head, encode_corrections(others, prev, exclude, size)])


def encode_corrections(clicks, prev, exclude, size):
    """encode::encode_corrections: channels 3..7 (positive disks, negative disks, prev, exclude)."""
    w, h = size
    pos = np.zeros((h, w), dtype=np.float32)
    neg = np.zeros((h, w), dtype=np.float32)
    for x, y, positive in clicks:
        disk(size, (x, y), pos if positive else neg)
    copy = lambda m: (m != 0).astype(np.float32) if m is not None else np.zeros((h, w), dtype=np.float32)
    return np.stack([pos, neg, copy(prev), copy(exclude)])


def resize_bilinear(src, dst_size):
    """encode::resize_bilinear: bilinear resampling (f32, pixel centres aligned, edges clamped)."""
    sh, sw = src.shape
    dw, dh = dst_size
    fx = F32(sw) / F32(dw)
    fy = F32(sh) / F32(dh)
    syf = np.clip((np.arange(dh, dtype=np.float32) + F32(0.5)) * fy - F32(0.5), F32(0.0), F32(sh - 1))
    y0 = syf.astype(np.int64)
    ty = (syf - np.trunc(syf))[:, None]
    y1 = np.minimum(y0 + 1, sh - 1)
    r0, r1 = src[y0], src[y1]
    if sw == dw:
        return r0 * (F32(1.0) - ty) + r1 * ty
    sxf = np.clip((np.arange(dw, dtype=np.float32) + F32(0.5)) * fx - F32(0.5), F32(0.0), F32(sw - 1))
    x0 = sxf.astype(np.int64)
    tx = sxf - np.trunc(sxf)
    x1 = np.minimum(x0 + 1, sw - 1)
    top = r0[:, x0] * (F32(1.0) - tx) + r0[:, x1] * tx
    bottom = r1[:, x0] * (F32(1.0) - tx) + r1[:, x1] * tx
    return top * (F32(1.0) - ty) + bottom * ty


# ----------------------------------------------------------------------------- phases


def phases_shifts(phases, size, working):
    """Phases::shifts: four phases when the input is at least 1.5× the working size (auto)."""
    large = 2 * size[0] >= 3 * working[0] and 2 * size[1] >= 3 * working[1]
    if phases == "1":
        return ONE
    if phases == "4":
        return FOUR
    return FOUR if large else ONE


def phases_shifts_at_scale(phases, scale):
    """Phases::shifts_at_scale: four phases for a metric window of scale ≥ 1.5 (auto)."""
    if phases == "1":
        return ONE
    if phases == "4":
        return FOUR
    return FOUR if scale >= 1.5 else ONE


def source_index(n, length, q):
    """phases::source_index: ⌊(x + ½ + q/4) · len / n⌋ clamped, for every working x."""
    x = np.arange(n, dtype=np.int64)
    num = np.maximum(4 * x + 2 + q, 0) * length
    return np.minimum(num // (4 * n), length - 1)


def sample_phase(src, working, shift):
    """phases::sample_phase: nearest-neighbour sampling on the grid shifted by `shift` quarters."""
    h, w = src.shape
    ys = source_index(working[1], h, shift[1])
    xs = source_index(working[0], w, shift[0])
    return src[ys[:, None], xs[None, :]]


def working_coord(p, length, n, q):
    """phases::working_coord: (p + ½) · n / len − ½ − q/4 in f32."""
    return (p + F32(0.5)) * F32(n) / F32(length) - F32(0.5) - F32(q) / F32(4.0)


def rust_round_f32(v):
    """f32::round: to the nearest integer, halves away from zero."""
    t = np.trunc(v)
    return t + np.sign(v) if abs(v - t) >= F32(0.5) else t


def click_in_phase(click, size, working, shift):
    """phases::click_in_phase: the working pixel of the phase nearest to an input pixel."""

    def axis(p, length, n, q):
        return min(int(max(rust_round_f32(working_coord(F32(p), length, n, q)), F32(0.0))), n - 1)

    return axis(click[0], size[0], working[0], shift[0]), axis(click[1], size[1], working[1], shift[1])


def add_resampled(src, shift, weight, dst):
    """phases::add_resampled: adds weight × the bilinear resampling of a phase's plane to dst (f32)."""
    sh, sw = src.shape
    dh, dw = dst.shape

    def taps(length, n, q):
        u = np.clip(working_coord(np.arange(length, dtype=np.float32), length, n, q), F32(0.0), F32(n - 1))
        i0 = u.astype(np.int64)
        return i0, np.minimum(i0 + 1, n - 1), u - np.trunc(u)

    y0, y1, ty = taps(dh, sh, shift[1])
    x0, x1, tx = taps(dw, sw, shift[0])
    ty = ty[:, None]
    r0, r1 = src[y0], src[y1]
    top = r0[:, x0] + (r0[:, x1] - r0[:, x0]) * tx
    bottom = r1[:, x0] + (r1[:, x1] - r1[:, x0]) * tx
    dst += weight * (top + (bottom - top) * ty)


# ----------------------------------------------------------------------------- windows


def depth_near(depth, at):
    """window::depth_near: the median valid depth within DEPTH_PROBE_RADIUS of `at`, or None."""
    r = DEPTH_PROBE_RADIUS
    h, w = depth.shape
    patch = depth[max(at[1] - r, 0) : min(at[1] + r + 1, h), max(at[0] - r, 0) : min(at[0] + r + 1, w)]
    v = patch[is_valid_depth(patch)]
    if v.size == 0:
        return None
    return F32(np.sort(v)[v.size // 2])


def place(c, extent, length):
    """window::place: the origin along one axis of a window of `extent` around `c`."""
    if length >= extent:
        return min(max(c - extent / 2.0, 0.0), length - extent)
    return (length - extent) / 2.0


class Window:
    """window::Window: the working grid's place on the input (scale, origin, working, input)."""

    def __init__(self, scale, origin, working, size):
        self.scale, self.origin, self.working, self.input = scale, origin, working, size

    @staticmethod
    def metric(camera, size, working, click, depth_m, pixel_mm, zoom):
        """Window::metric: the window of scale pixel_mm · f / z around the click."""
        if (camera["width"], camera["height"]) != size:
            raise invalid(
                "camera",
                f"the intrinsics are for {camera['width']}x{camera['height']} images but the depth map is "
                f"{size[0]}x{size[1]}",
            )
        if not (np.isfinite(depth_m) and depth_m > 0 and depth_m < 1e4):
            raise invalid("depth", f"{depth_m} m at the click is not a depth")
        focal = 0.5 * (camera["fx"] + camera["fy"])
        scale = pixel_mm * 1e-3 * focal / float(depth_m) * zoom
        scale = min(max(scale, SCALE_RANGE[0]), SCALE_RANGE[1])
        return Window.around((click[0] + 0.5, click[1] + 0.5), scale, working, size)

    @staticmethod
    def around(centre, scale, working, size):
        """Window::around: the window of `scale` centred on `centre`, moved inside the image."""
        ew, eh = working[0] * scale, working[1] * scale
        return Window(
            scale, (place(centre[0], ew, float(size[0])), place(centre[1], eh, float(size[1]))), working, size
        )

    def source_index(self, n, a, q):
        """Window::source_index: the input index read by each working index along axis `a` (-1 outside)."""
        o = self.origin[a]
        length = self.input[a]
        s = np.floor(o + (np.arange(n, dtype=np.float64) + 0.5 + q / 4.0) * self.scale)
        inside = (s >= 0.0) & (s < float(length))
        return np.where(inside, s, -1).astype(np.int64)

    def sample(self, src, shift, fill):
        """Window::sample: nearest-neighbour sampling on the shifted grid, `fill` outside."""
        w, h = self.working
        ys = self.source_index(h, 1, shift[1])
        xs = self.source_index(w, 0, shift[0])
        out = src[np.maximum(ys, 0)[:, None], np.maximum(xs, 0)[None, :]]
        return np.where((ys >= 0)[:, None] & (xs >= 0)[None, :], out, fill).astype(src.dtype)

    def to_working(self, p, shift):
        """Window::to_working: the working pixel holding input pixel `p`, or None outside."""

        def axis(c, o, q, n):
            x = math.floor((c + 0.5 - o) / self.scale - q / 4.0)
            return x if 0 <= x < n else None

        x = axis(p[0], self.origin[0], shift[0], self.working[0])
        y = axis(p[1], self.origin[1], shift[1], self.working[1])
        return None if x is None or y is None else (x, y)

    def to_working_near(self, p, shift):
        """Window::to_working_near: to_working, a pixel just off a shifted grid taken to the nearest."""

        def axis(c, o, q, n):
            x = math.floor((c + 0.5 - o) / self.scale - q / 4.0)
            return min(max(x, 0), n - 1) if -1 <= x <= n else None

        x = axis(p[0], self.origin[0], shift[0], self.working[0])
        y = axis(p[1], self.origin[1], shift[1], self.working[1])
        return None if x is None or y is None else (x, y)

    def add_resampled(self, plane, shift, weight, dst):
        """Window::add_resampled: adds weight × the plane resampled bilinearly to dst (f32)."""
        w, h = self.working
        inv = 1.0 / self.scale

        def taps(o, q, count, n):
            start = (0.5 - o) * inv - 0.5 - q / 4.0
            x = start + np.arange(count, dtype=np.float64) * inv
            ok = (x >= -1.0) & (x <= float(n))
            x = np.clip(x, 0.0, float(n - 1))
            i0 = x.astype(np.int64)
            return ok, i0, np.minimum(i0 + 1, n - 1), (x - i0).astype(np.float32)

        okx, x0, x1, tx = taps(self.origin[0], shift[0], dst.shape[1], w)
        oky, y0, y1, ty = taps(self.origin[1], shift[1], dst.shape[0], h)
        ty = ty[:, None]
        r0, r1 = plane[y0], plane[y1]
        top = r0[:, x0] + (r0[:, x1] - r0[:, x0]) * tx
        bottom = r1[:, x0] + (r1[:, x1] - r1[:, x0]) * tx
        add = weight * (top + (bottom - top) * ty)
        both = oky[:, None] & okx[None, :]
        dst[both] += add[both]


# ----------------------------------------------------------------------------- the segmenter


def sigmoid_f32(x):
    """tensor::sigmoid: 1 / (1 + e^−x) for x ≥ 0, else e^x / (1 + e^x), in f32 (e^x correctly rounded)."""
    x = x.astype(np.float32)
    e = np.exp(-np.abs(x).astype(np.float64)).astype(np.float32)
    one = F32(1.0)
    return np.where(x >= 0, one / (one + e), e / (one + e)).astype(np.float32)


def query_check(depth, clicks, prev, exclude):
    """Query::check: clicks inside, a positive one, positives on valid depth, masks of the depth's size."""
    h, w = depth.shape
    if not clicks:
        raise invalid("clicks", "no click: give at least one positive click")
    if not any(c[2] for c in clicks):
        raise invalid("clicks", "only negative clicks: give at least one positive click")
    for x, y, positive in clicks:
        if x >= w or y >= h:
            raise invalid("click", f"({x}, {y}) is outside the {w}x{h} depth map")
        d = depth[y, x]
        if positive and not is_valid_depth(d):
            raise invalid("click", f"({x}, {y}) is on invalid depth ({d}): click on a measured pixel")
    for what, m in (("previous mask", prev), ("exclusion mask", exclude)):
        if m is not None and m.shape != depth.shape:
            raise invalid(what, f"{m.shape[1]}x{m.shape[0]} but the depth map is {w}x{h}")


def bounding_box(mask):
    """segment::bounding_box: (x0, y0, x1, y1), ends excluded, of the nonzero pixels, or None."""
    ys, xs = np.nonzero(mask)
    if ys.size == 0:
        return None
    return int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1


def zoomed(clicks, prev, win, zoom_in):
    """Segmenter::zoomed: the window around the previous mask and clicks of a corrective query, or `win`."""
    if prev is None or zoom_in <= 1.0 or len(clicks) < 2:
        return win
    box = bounding_box(prev)
    if box is None:
        return win
    x0, y0, x1, y1 = box
    for x, y, positive in clicks:
        if positive:
            x0, y0, x1, y1 = min(x0, x), min(y0, y), max(x1, x + 1), max(y1, y + 1)
    bw, bh = (x1 - x0) * ZOOM_EXPANSION, (y1 - y0) * ZOOM_EXPANSION
    need = max(bw / win.working[0], bh / win.working[1])
    scale = max(min(max(need, win.scale / zoom_in), win.scale), SCALE_RANGE[0])
    centre = (0.5 * (x0 + x1), 0.5 * (y0 + y1))
    z = Window.around(centre, scale, win.working, win.input)
    anchor = next((x, y) for x, y, p in clicks if p)
    return z if z.to_working(anchor, (0, 0)) is not None else win


def mirror(a, flip):
    """segment::mirror: a plane under the mirrors (x, y)."""
    if flip[0]:
        a = a[:, ::-1]
    if flip[1]:
        a = a[::-1, :]
    return np.ascontiguousarray(a)


def mirror_pixel(p, size, flip):
    """segment::mirror_pixel: a pixel under the mirrors (x, y)."""
    return (size[0] - 1 - p[0] if flip[0] else p[0], size[1] - 1 - p[1] if flip[1] else p[1])


def encode_batch(config, depth, clicks, prev, exclude, camera, views, phases, zoom_in):
    """Segmenter::run_here, first half: the grid, its phases and the input of every phase and view."""
    h, w = depth.shape
    anchor = next((x, y) for x, y, p in clicks if p)
    d = depth[anchor[1], anchor[0]]
    cw, ch = config["width"], config["height"]
    encoding = config["click"]
    pixel_mm = F32(config.get("pixel_mm", 0.0))
    if camera is not None and pixel_mm > 0.0:
        z = depth_near(depth, anchor)
        z = d if z is None else z
        win = Window.metric(camera, (w, h), (cw, ch), anchor, z, float(pixel_mm), 1.0)
        grid = zoomed(clicks, prev, win, zoom_in)
        shifts = phases_shifts_at_scale(phases, grid.scale)
    else:
        grid = None
        shifts = phases_shifts(phases, (w, h), (cw, ch))
    batch, work_clicks = [], []
    for shift in shifts:
        if grid is None:
            work_depth = sample_phase(depth, (cw, ch), shift)

            def at(c):
                if shift == (0, 0):
                    return to_working(c, (w, h), (cw, ch))
                return click_in_phase(c, (w, h), (cw, ch), shift)

            work_list = [at((x, y)) + (p,) for x, y, p in clicks]
            work_prev = sample_phase(prev, (cw, ch), shift) if prev is not None else None
            work_excl = sample_phase(exclude, (cw, ch), shift) if exclude is not None else None
            wc = at(anchor)
        else:
            work_depth = grid.sample(depth, shift, np.float32(np.inf))
            work_list = []
            for x, y, p in clicks:
                q = grid.to_working_near((x, y), shift)
                if q is not None:
                    work_list.append(q + (p,))
            work_prev = grid.sample(prev, shift, 0) if prev is not None else None
            work_excl = grid.sample(exclude, shift, 0) if exclude is not None else None
            wc = grid.to_working_near(anchor, shift)
            if wc is None:
                raise PilesegError(f"click: ({anchor[0]}, {anchor[1]}) is outside the model's window")
        work_depth = work_depth.astype(np.float32).copy()
        if not is_valid_depth(work_depth[wc[1], wc[0]]):
            # The nearest working pixel fell on a hole: use the click's own depth there.
            work_depth[wc[1], wc[0]] = d
        work_clicks.append(wc)
        for flip in VIEWS[:views]:
            view_depth = mirror(work_depth, flip)
            click = mirror_pixel(wc, (cw, ch), flip)
            if encoding == "clicks":
                mirrored = [mirror_pixel((x, y), (cw, ch), flip) + (p,) for x, y, p in work_list]
                vp = mirror(work_prev, flip) if work_prev is not None else None
                ve = mirror(work_excl, flip) if work_excl is not None else None
                batch.append(encode_clicks(view_depth, (cw, ch), mirrored, vp, ve))
            else:
                batch.append(encode_input(view_depth, (cw, ch), click, encoding))
    x = np.ascontiguousarray(np.stack(batch), dtype=np.float32)
    return x, grid, shifts, work_clicks


def run_here(session, config, depth, clicks, prev, exclude, camera, views, phases, zoom_in):
    """Segmenter::run_here: encode every phase and view, run the network, average the mask probabilities."""
    x, grid, shifts, work_clicks = encode_batch(
        config, depth, clicks, prev, exclude, camera, views, phases, zoom_in
    )
    cw, ch = config["width"], config["height"]
    encoding = config["click"]
    (logits,) = session.run(["mask"], {"input": x})
    logits = logits.reshape(len(shifts), views, ch, cw).astype(np.float32)
    weight = F32(1.0) / F32(views)
    work_mask = np.zeros((len(shifts), ch, cw), dtype=np.float32)
    for p in range(len(shifts)):
        for v, flip in enumerate(VIEWS[:views]):
            view_mask = logits[p, v]
            if encoding == "translated":
                dx, dy = centre_shift(mirror_pixel(work_clicks[p], (cw, ch), flip), cw, ch)
                view_mask = translate(view_mask, (-dx, -dy), np.float32(-np.inf))
            work_mask[p] += weight * mirror(sigmoid_f32(view_mask), flip)
    return work_mask, grid, shifts


def resample(planes, grid, shifts, size):
    """segment::resample: the phases' planes resampled to the input size and averaged (f32)."""
    w, h = size
    if grid is not None:
        dst = np.zeros((h, w), dtype=np.float32)
        weight = F32(1.0) / F32(len(shifts))
        for plane, shift in zip(planes, shifts):
            grid.add_resampled(plane, shift, weight, dst)
        return dst
    if shifts == ONE:
        return resize_bilinear(planes[0], (w, h)).astype(np.float32)
    dst = np.zeros((h, w), dtype=np.float32)
    weight = F32(1.0) / F32(len(shifts))
    for plane, shift in zip(planes, shifts):
        add_resampled(plane, shift, weight, dst)
    return dst


def cut(work_mask, grid, shifts, size, threshold, exclude):
    """Segmenter::cut: the working probability cut at the threshold, resampled and cut at ½, less excluded."""
    work_cut = (work_mask >= threshold).astype(np.float32)
    up = resample(work_cut, grid, shifts, size)
    mask = (up >= F32(0.5)).astype(np.uint8)
    if exclude is not None:
        mask &= (exclude == 0).astype(np.uint8)
    return mask


def segment_query(
    session,
    config,
    depth,
    clicks,
    prev=None,
    exclude=None,
    camera=None,
    threshold=F32(DEFAULT_THRESHOLD),
    views=1,
    phases="auto",
    zoom_in=DEFAULT_ZOOM_IN,
):
    """Segmenter::segment_query: the 0/1 mask (the depth's size) of the object the clicks pick."""
    query_check(depth, clicks, prev, exclude)
    work_mask, grid, shifts = run_here(
        session, config, depth, clicks, prev, exclude, camera, views, phases, zoom_in
    )
    return cut(work_mask, grid, shifts, (depth.shape[1], depth.shape[0]), threshold, exclude)


def overlay(depth, mask, clicks):
    """cli::segment::overlay: depth as gray (near = bright), the mask green, clicks red / blue."""
    valid = is_valid_depth(depth)
    vals = depth[valid]
    lo = vals.min() if vals.size else F32(np.inf)
    hi = vals.max() if vals.size else F32(-np.inf)
    span = max(F32(hi - lo), F32_MIN_POSITIVE) if vals.size else F32(np.inf)
    with np.errstate(invalid="ignore", over="ignore"):
        g = F32(40.0) + F32(215.0) * (hi - depth) / span
    g = np.where(valid, np.clip(np.nan_to_num(g, nan=0.0), 0, 255), 0).astype(np.uint8)
    third = g // 3
    out = np.stack([g, g, g], axis=-1)
    inside = mask != 0
    green = np.minimum(third.astype(np.uint16) + 170, 255).astype(np.uint8)
    out[inside] = np.stack([third, green, third], axis=-1)[inside]
    h, w = depth.shape
    for x, y, positive in clicks:
        out[max(y - 2, 0) : min(y + 3, h), max(x - 2, 0) : min(x + 3, w)] = (
            (255, 0, 0) if positive else (40, 90, 255)
        )
    return out


# ----------------------------------------------------------------------------- command line


def parse_click(s):
    """cli::segment::parse_click: `X,Y` as two unsigned integers."""
    if "," not in s:
        raise argparse.ArgumentTypeError(f"`{s}` is not X,Y")
    x, y = s.split(",", 1)

    def p(v):
        v = v.strip()
        if not re.fullmatch(r"\+?[0-9]+", v):
            raise argparse.ArgumentTypeError(f"`{v}` in `{s}`: invalid digit found in string")
        return int(v)

    return p(x), p(y)


RUST_FLOAT = re.compile(r"[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)", re.I)


def parse_f32(s):
    """Rust's `str::parse::<f32>`: the decimal rounded once to the nearest f32 (ties to even)."""
    if not RUST_FLOAT.fullmatch(s):
        raise ValueError(s)
    v = float(s)
    with np.errstate(over="ignore"):
        best = F32(v)
    if not (math.isfinite(v) and np.isfinite(best)):
        return best
    exact = Fraction(s)
    for n in (np.nextafter(best, F32(-np.inf)), np.nextafter(best, F32(np.inf))):
        dn, db = abs(Fraction(float(n)) - exact), abs(Fraction(float(best)) - exact)
        if dn < db or (dn == db and int(n.view(np.uint32)) % 2 == 0):
            best = n
    return F32(best)


def parse_threshold(s):
    """cli::segment::parse_threshold: an f32 in (0, 1)."""
    try:
        t = parse_f32(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"`{s}`: invalid float literal")
    if t > 0.0 and t < 1.0:
        return t
    raise argparse.ArgumentTypeError(f"{t} is not in (0, 1)")


def parse_scale(s):
    """cli::segment::parse_scale: an f64, finite and > 0."""
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"`{s}`: invalid float literal")
    if math.isfinite(v) and v > 0.0:
        return v
    raise argparse.ArgumentTypeError(f"{v} must be finite and > 0")


class ClickAction(argparse.Action):
    """cli::segment::click_order / ordered_clicks: every click in command-line order."""

    def __call__(self, parser, namespace, values, option_string=None):
        clicks = getattr(namespace, "clicks", None) or []
        clicks.append((values[0], values[1], self.const))
        namespace.clicks = clicks


def read_config(session):
    """FcnDolConfig::from_json of the ONNX metadata `pileseg.config`."""
    meta = session.get_modelmeta().custom_metadata_map
    if "pileseg.config" not in meta:
        raise PilesegError(
            "the ONNX model has no `pileseg.config` metadata: export it with `pileseg export onnx`"
        )
    config = json.loads(meta["pileseg.config"])
    config.setdefault("pixel_mm", 0.0)
    config.setdefault("fine", 0)
    if config.get("click") not in CHANNELS:
        raise PilesegError(f"unknown click encoding {config.get('click')!r} in the model's config")
    channels = session.get_inputs()[0].shape[1]
    if isinstance(channels, int) and channels != CHANNELS[config["click"]]:
        raise PilesegError(f"the model takes {channels} channels but its config says {config['click']}")
    return config


def open_onnx(path):
    """An ONNX Runtime session of the exported network (CPU)."""
    import onnxruntime as ort  # here, so that tools/torch/segment.py needs torch alone

    return ort.InferenceSession(path, ort.SessionOptions(), providers=["CPUExecutionProvider"])


def main(argv=None, open_session=open_onnx, model_help="the network exported by `pileseg export onnx`"):
    """cli::segment::run: `pileseg segment` with an ONNX network (or any `open_session(path)`
    giving an object with ONNX Runtime's `run`, `get_modelmeta` and `get_inputs`)."""
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--model", required=True, help=model_help)
    ap.add_argument(
        "--depth",
        required=True,
        help="16-bit depth PNG (value × --depth-scale-mm = mm, 0 = invalid) or a PFM in metres",
    )
    ap.add_argument(
        "--click",
        type=parse_click,
        action=ClickAction,
        const=True,
        dest="clicks",
        required=True,
        metavar="X,Y",
        help="a positive click (repeatable)",
    )
    ap.add_argument(
        "--neg-click",
        type=parse_click,
        action=ClickAction,
        const=False,
        dest="clicks",
        metavar="X,Y",
        help="a negative click (repeatable)",
    )
    ap.add_argument("--prev-mask", help="the previous mask (8-bit PNG, nonzero inside)")
    ap.add_argument("--exclude", help="the objects already accepted (8-bit PNG, nonzero = taken)")
    ap.add_argument(
        "--camera", help="camera.json, scene.json or a BOP camera file (default: beside the depth)"
    )
    ap.add_argument(
        "--depth-scale-mm",
        type=parse_scale,
        help="millimetres per depth PNG unit (default: the camera file's, else 1)",
    )
    ap.add_argument("--allow-lossy", action="store_true", help="accept an 8-bit grayscale depth PNG")
    ap.add_argument(
        "--threshold",
        type=parse_threshold,
        default=F32(DEFAULT_THRESHOLD),
        help="mask probability threshold (0.8)",
    )
    ap.add_argument("--views", type=int, choices=[1, 2, 4], default=1, help="mirror views averaged (1)")
    ap.add_argument("--phases", choices=["auto", "1", "4"], default="auto", help="sub-pixel phases (auto)")
    ap.add_argument(
        "--zoom-in", type=float, default=DEFAULT_ZOOM_IN, help="largest zoom-in of a corrective query (1.25)"
    )
    ap.add_argument("--out", required=True, help="the mask PNG (8-bit, 255 inside)")
    ap.add_argument("--overlay", help="an RGB overlay of the mask on the depth map")
    args = ap.parse_args(argv)
    try:
        run(args, open_session)
    except PilesegError as e:
        print(f"pileseg: {e}", file=sys.stderr)
        return 2 if e.usage else 1
    return 0


def run(args, open_session=open_onnx):
    """cli::segment::run, after the arguments are parsed."""
    outputs = [("--out", args.out)] + ([("--overlay", args.overlay)] if args.overlay else [])
    inputs = [("--depth", args.depth), ("--model", args.model)]
    inputs += [
        (f, p)
        for f, p in (("--prev-mask", args.prev_mask), ("--exclude", args.exclude), ("--camera", args.camera))
        if p
    ]
    for i, (flag, out) in enumerate(outputs):
        o = os.path.realpath(out)
        for in_flag, inp in inputs:
            if os.path.realpath(inp) == o:
                raise invalid(flag, f"{out} is also {in_flag}: it would overwrite an input")
        for other_flag, other in outputs[:i]:
            if os.path.realpath(other) == o:
                raise invalid(flag, f"{out} is also {other_flag}")
    if not (1.0 <= args.zoom_in <= MAX_ZOOM_IN):
        raise invalid("zoom-in", f"{args.zoom_in} is not in [1, {MAX_ZOOM_IN}]")
    if args.camera is not None:
        camera = (args.camera, camera_file_read(args.camera))
    else:
        camera = camera_file_next_to(args.depth)
    scale = resolve_depth_scale(args.depth_scale_mm, camera[1] if camera else None)
    depth = read_depth_m(args.depth, scale, args.allow_lossy)
    h, w = depth.shape
    if camera is not None:
        try:
            check_matches(camera[1], w, h)
        except PilesegError as e:
            raise format_error(camera[0], str(e))
    if not os.path.isfile(args.model):
        raise PilesegError(f"{args.model}: No such file or directory")
    session = open_session(args.model)
    config = read_config(session)
    if config["pixel_mm"] > 0.0 and camera is None:
        print(
            f"pileseg: no camera file for {args.depth} (--camera, or camera.json beside it): the model sees the "
            "whole image, as if it came from the default setup",
            file=sys.stderr,
        )
    clicks = args.clicks
    if config["click"] != "clicks" and (len(clicks) > 1 or args.prev_mask or args.exclude):
        print(
            "pileseg: this model takes one click; it uses the first positive one (and --exclude)",
            file=sys.stderr,
        )
    prev = read_mask(args.prev_mask, (w, h), "the previous mask") if args.prev_mask else None
    exclude = read_mask(args.exclude, (w, h), "the exclusion mask") if args.exclude else None
    intrinsics = camera[1]["intrinsics"] if camera else None
    try:
        mask = segment_query(
            session,
            config,
            depth,
            clicks,
            prev,
            exclude,
            intrinsics,
            args.threshold,
            args.views,
            args.phases,
            args.zoom_in,
        )
    except PilesegError as e:
        m = re.match(r"invalid (.*?): (.*)", str(e), re.S)
        if m:
            raise PilesegError(f"invalid {m.group(1)} on {args.depth}: {m.group(2)}")
        raise
    write_png(args.out, mask * 255)
    if args.overlay:
        write_png(args.overlay, overlay(depth, mask, clicks))
    print(f"mask: {int(mask.sum())} pixels, written to {args.out}", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
