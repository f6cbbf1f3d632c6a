"""The twin (fcn_dol.py) on the network inputs that `cargo run --release --example
onnx_inputs -- MODEL DATASET SCENES DIR` wrote: the largest difference of its probabilities
from pileseg's, over every pixel of every click.

    pip install torch safetensors numpy
    python tools/torch/compare.py MODEL.safetensors DIR
"""
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fcn_dol import FcnDol  # noqa: E402


def main(model_path: str, d: Path) -> None:
    model = FcnDol.load(model_path).eval()
    worst_p = worst_l = 0.0
    clicks = 0
    for line in (d / "shapes.txt").read_text().split("\n"):
        if not line.strip():
            continue
        k, n, c, h, w = (int(v) for v in line.split())
        x = torch.from_numpy(np.fromfile(d / f"{k}.input.f32", dtype="<f4").reshape(n, c, h, w))
        ours = np.fromfile(d / f"{k}.logits.f32", dtype="<f4").reshape(n, 2, h, w).astype(np.float64)
        with torch.no_grad():
            theirs = model(x).numpy().astype(np.float64)
        worst_l = max(worst_l, float(np.abs(theirs - ours).max()))
        sig = lambda v: 1.0 / (1.0 + np.exp(-v))  # noqa: E731
        worst_p = max(worst_p, float(np.abs(sig(theirs) - sig(ours)).max()))
        clicks += 1
    print(f"{clicks} clicks: largest probability difference {worst_p:.3g}, largest logit difference {worst_l:.3g}")


if __name__ == "__main__":
    main(sys.argv[1], Path(sys.argv[2]))
