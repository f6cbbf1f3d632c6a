"""Runs ONNX Runtime on the model that `cargo run --release --example onnx_golden -- DIR`
wrote, for the golden test tests/onnx_export.rs: checks the model with the ONNX checker
(full_check, shape inference included) and writes ORT's outputs as raw little-endian float32.

    pip install numpy onnx onnxruntime
    python tools/onnx_golden.py tests/golden/onnx

Writes DIR/mask.f32 and DIR/contours.f32 ([2, 1, 24, 40] each) and prints the versions used.
"""
import sys
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort

SHAPE = (2, 7, 24, 40)


def main(d: Path) -> None:
    model = onnx.load(str(d / "tiny.onnx"))
    onnx.checker.check_model(model, full_check=True)
    x = np.fromfile(d / "input.f32", dtype="<f4").reshape(SHAPE)
    sess = ort.InferenceSession(str(d / "tiny.onnx"), providers=["CPUExecutionProvider"])
    mask, contours = sess.run(["mask", "contours"], {"input": x})
    mask.astype("<f4").tofile(d / "mask.f32")
    contours.astype("<f4").tofile(d / "contours.f32")
    print(f"onnx {onnx.__version__}, onnxruntime {ort.__version__}: mask {mask.shape}, contours {contours.shape}")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
