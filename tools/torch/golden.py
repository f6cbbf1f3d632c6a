"""The golden of tests/torch_twin.rs: the twin (fcn_dol.py) run on the tiny model and the
input batch of tests/golden/onnx/ (tools/examples/onnx_golden.rs made them), its logits
written as raw little-endian float32 [2, 2, 24, 40] (contours, mask), and the model saved
again by the twin (tiny_resaved.safetensors), which pileseg must load as the same weights.

    pip install torch safetensors numpy
    python tools/torch/golden.py tests/golden/onnx tests/golden/torch
"""
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fcn_dol import FcnDol  # noqa: E402

SHAPE = (2, 7, 24, 40)


def main(src: Path, out: Path) -> None:
    model = FcnDol.load(src / "tiny.safetensors").eval()
    x = torch.from_numpy(np.fromfile(src / "input.f32", dtype="<f4").reshape(SHAPE))
    with torch.no_grad():
        logits = model(x).numpy()
    out.mkdir(parents=True, exist_ok=True)
    logits.astype("<f4").tofile(out / "logits.f32")
    model.save(out / "tiny_resaved.safetensors")
    print(f"torch {torch.__version__}: logits {logits.shape} written to {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
