"""Runs an exported model (`pileseg export onnx`) with ONNX Runtime on the inputs that
`cargo run --release --example onnx_inputs -- MODEL DATASET SCENES DIR` wrote, and prints
how far its probabilities are from pileseg's (the largest difference of sigmoid(logit) over
every pixel of every click, mask and contour channels).

    pip install numpy onnxruntime
    python tools/onnx_compare.py MODEL.onnx DIR
"""
import sys
from pathlib import Path

import numpy as np
import onnxruntime as ort


def sigmoid(x):
    return 1.0 / (1.0 + np.exp(-x.astype(np.float64)))


def main(model: str, d: Path) -> None:
    sess = ort.InferenceSession(model, providers=["CPUExecutionProvider"])
    worst_p, worst_l, clicks = 0.0, 0.0, 0
    for line in (d / "shapes.txt").read_text().split("\n"):
        if not line.strip():
            continue
        k, n, c, h, w = (int(v) for v in line.split())
        x = np.fromfile(d / f"{k}.input.f32", dtype="<f4").reshape(n, c, h, w)
        ours = np.fromfile(d / f"{k}.logits.f32", dtype="<f4").reshape(n, 2, h, w)
        mask, contours = sess.run(["mask", "contours"], {"input": x})
        theirs = np.concatenate([contours, mask], axis=1)
        worst_l = max(worst_l, float(np.abs(theirs - ours).max()))
        worst_p = max(worst_p, float(np.abs(sigmoid(theirs) - sigmoid(ours)).max()))
        clicks += 1
    print(f"{clicks} clicks: largest probability difference {worst_p:.3g}, largest logit difference {worst_l:.3g}")


if __name__ == "__main__":
    main(sys.argv[1], Path(sys.argv[2]))
