"""Runs an exported model (`pileseg export onnx`) with ONNX Runtime on the inputs that
`cargo run --release --example onnx_inputs -- MODEL DATASET SCENES DIR` wrote, and prints
how far its probabilities are from pileseg's (the largest difference of sigmoid(logit) over
every pixel of every click, mask and contour channels).

    pip install numpy onnxruntime onnx
    python tools/onnx_compare.py MODEL.onnx DIR [--reference]

With `--reference` the same inputs also run through ONNX's own reference implementation
(`onnx.reference.ReferenceEvaluator`, numpy; about a second an image), which tells the
runtime's float error from the exporter's.
"""
import sys
from pathlib import Path

import numpy as np
import onnxruntime as ort


def sigmoid(x):
    return 1.0 / (1.0 + np.exp(-x.astype(np.float64)))


def main(model: str, d: Path, reference: bool) -> None:
    sess = ort.InferenceSession(model, providers=["CPUExecutionProvider"])
    ref = None
    if reference:
        import onnx
        from onnx.reference import ReferenceEvaluator

        ref = ReferenceEvaluator(onnx.load(model))
    worst_p, worst_l, clicks = 0.0, 0.0, 0
    ref_p, ref_l = 0.0, 0.0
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
        if ref is not None:
            for b in range(n):
                m, cnt = ref.run(["mask", "contours"], {"input": x[b : b + 1]})
                r = np.concatenate([cnt, m], axis=1)
                ref_l = max(ref_l, float(np.abs(r - ours[b : b + 1]).max()))
                ref_p = max(ref_p, float(np.abs(sigmoid(r) - sigmoid(ours[b : b + 1])).max()))
        clicks += 1
    print(
        f"{clicks} clicks: ONNX Runtime: largest probability difference {worst_p:.3g}, "
        f"largest logit difference {worst_l:.3g}"
    )
    if ref is not None:
        print(f"{clicks} clicks: ONNX reference: largest probability difference {ref_p:.3g}, largest logit difference {ref_l:.3g}")


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4) or (len(sys.argv) == 4 and sys.argv[3] != "--reference"):
        sys.exit("usage: onnx_compare.py MODEL.onnx DIR [--reference]")
    main(sys.argv[1], Path(sys.argv[2]), len(sys.argv) == 4)
