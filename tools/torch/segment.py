"""`pileseg segment` with the PyTorch twin: the pre- and post-processing of
tools/onnx_segment.py (a port of pileseg's segmenter) around fcn_dol.py, on pileseg
weights (safetensors). Gives the same mask as `pileseg segment` on the same weights.

    pip install torch safetensors numpy
    python tools/torch/segment.py --model M.safetensors --depth D.png --click X,Y --out mask.png

Every flag of tools/onnx_segment.py works (`--neg-click`, `--prev-mask`, `--exclude`,
`--camera`, `--depth-scale-mm`, `--threshold`, `--views`, `--phases`, `--zoom-in`, ...).
"""
import json
import sys
from pathlib import Path
from types import SimpleNamespace

import torch

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))
from fcn_dol import CHANNELS, FcnDol  # noqa: E402
import onnx_segment  # noqa: E402


class TorchSession:
    """The twin behind the interface onnx_segment.py runs a network through."""

    def __init__(self, path):
        self.model = FcnDol.load(path).eval()

    def run(self, names, feeds):
        with torch.no_grad():
            logits = self.model(torch.from_numpy(feeds["input"])).numpy()
        outputs = {"contours": logits[:, 0:1], "mask": logits[:, 1:2]}
        return [outputs[n] for n in names]

    def get_modelmeta(self):
        config = {k: v for k, v in self.model.config.items()}
        return SimpleNamespace(custom_metadata_map={"pileseg.config": json.dumps(config)})

    def get_inputs(self):
        return [SimpleNamespace(shape=["N", CHANNELS[self.model.config["click"]], "H", "W"])]


if __name__ == "__main__":
    sys.exit(
        onnx_segment.main(open_session=TorchSession, model_help="pileseg weights (safetensors) for the twin")
    )
