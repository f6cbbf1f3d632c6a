"""The PyTorch twin of pileseg's FCN-DOL network (src/model/net.rs): the same layers, the
same parameter names (a pileseg safetensors file loads with `strict=True`), the same
configuration in the file's metadata, so that weights go both ways.

    pip install torch safetensors numpy

    from fcn_dol import FcnDol
    model = FcnDol.load("assets/fcn_dol.safetensors")    # config from the file
    logits = model(x)                                    # x: [N, C, H, W] as pileseg encodes it
    model.save("M2.safetensors")                         # pileseg loads it

The network: a stem and a stride-2 3x3 conv per lower level, each conv followed by GroupNorm
(no conv bias) and ReLU; residual blocks `relu(x + gn(conv(relu(gn(conv(x))))))`; a decoder
of 2x2 stride-2 transposed convs added to the encoder's output, then conv-GN-ReLU; a 1x1
head to 2 channels (contour logits, mask logits). With a fine level the coarse levels see the
input's odd pixels and a full-size level corrects the coarse logits upsampled bilinearly.
"""

import json

import torch
from torch import nn
import torch.nn.functional as F

EPS = 1e-5  # GroupNorm's epsilon (PyTorch's default, pileseg's too)
CHANNELS = {"translated": 4, "disk": 3, "clicks": 7}


class ConvNorm(nn.Module):
    """Conv (no bias) -> GroupNorm, names `conv.weight`, `norm.weight`, `norm.bias`."""

    def __init__(self, cin, cout, groups, stride=1):
        super().__init__()
        self.conv = nn.Conv2d(cin, cout, 3, stride=stride, padding=1, bias=False)
        self.norm = nn.GroupNorm(groups, cout, eps=EPS)

    def forward(self, x, relu=True):
        h = self.norm(self.conv(x))
        return F.relu(h) if relu else h


class ResBlock(nn.Module):
    """`relu(x + b(relu(a(x))))`."""

    def __init__(self, c, groups):
        super().__init__()
        self.a = ConvNorm(c, c, groups)
        self.b = ConvNorm(c, c, groups)

    def forward(self, x):
        return F.relu(x + self.b(self.a(x), relu=False))


class Level(nn.Module):
    def __init__(self, cin, cout, groups, blocks, stride):
        super().__init__()
        self.entry = ConvNorm(cin, cout, groups, stride)
        self.blocks = blocks
        for b in range(blocks):
            setattr(self, f"block{b}", ResBlock(cout, groups))

    def forward(self, x):
        h = self.entry(x)
        for b in range(self.blocks):
            h = getattr(self, f"block{b}")(h)
        return h


class Up(nn.Module):
    def __init__(self, cin, cout, groups):
        super().__init__()
        self.up = nn.ConvTranspose2d(cin, cout, 2, stride=2, bias=True)
        self.fuse = ConvNorm(cout, cout, groups)

    def forward(self, x, skip):
        return self.fuse(self.up(x) + skip)


class Fine(nn.Module):
    """The full-resolution level (`fine.` parameters)."""

    def __init__(self, cin, top, c, groups):
        super().__init__()
        self.entry = ConvNorm(cin, c, groups)
        self.up = nn.ConvTranspose2d(top, c, 2, stride=2, bias=True)
        self.fuse = ConvNorm(c, c, groups)
        self.block = ResBlock(c, groups)
        self.head = nn.Conv2d(c, 2, 1, bias=True)
        nn.init.zeros_(self.head.weight)
        nn.init.zeros_(self.head.bias)

    def forward(self, x, top, coarse):
        h = self.fuse(self.entry(x) + self.up(top))
        correction = self.head(self.block(h))
        up = F.interpolate(coarse, scale_factor=2, mode="bilinear", align_corners=False)
        return up + correction


class FcnDol(nn.Module):
    """FCN-DOL of `config` (the dict of a pileseg weights file's `config` metadata)."""

    def __init__(self, config):
        super().__init__()
        self.config = dict(config)
        w, g, blocks = config["widths"], config["groups"], config["blocks"]
        cin = CHANNELS[config["click"]]
        self.levels = len(w)
        for l in range(len(w)):
            src = cin if l == 0 else w[l - 1]
            setattr(self, f"enc{l}", Level(src, w[l], g, blocks, 1 if l == 0 else 2))
        for l in reversed(range(len(w) - 1)):
            setattr(self, f"dec{l}", Up(w[l + 1], w[l], g))
        self.head = nn.Conv2d(w[0], 2, 1, bias=True)
        self.fine = Fine(cin, w[0], config["fine"], g) if config.get("fine", 0) > 0 else None

    def size_multiple(self):
        return 2 ** (self.levels - 1) * (2 if self.fine is not None else 1)

    def forward(self, x):
        """Logits `[N, 2, H, W]` (contours, mask) of the input `[N, C, H, W]`."""
        m = self.size_multiple()
        if x.shape[1] != CHANNELS[self.config["click"]] or x.shape[2] % m or x.shape[3] % m:
            raise ValueError(f"input {tuple(x.shape)}: need [N, {CHANNELS[self.config['click']]}, H, W], H, W multiples of {m}")
        h = x[:, :, 1::2, 1::2] if self.fine is not None else x
        skips = []
        for l in range(self.levels):
            h = getattr(self, f"enc{l}")(h)
            skips.append(h)
        for l in reversed(range(self.levels - 1)):
            h = getattr(self, f"dec{l}")(h, skips[l])
        coarse = self.head(h)
        return self.fine(x, h, coarse) if self.fine is not None else coarse

    @staticmethod
    def load(path):
        """A model from a pileseg weights file (the architecture from its `config`)."""
        from safetensors import safe_open
        from safetensors.torch import load_file

        with safe_open(str(path), framework="pt") as f:
            meta = f.metadata() or {}
        if "config" not in meta:
            raise ValueError(f"{path}: no `config` in the metadata: not a pileseg FCN-DOL weights file")
        model = FcnDol(json.loads(meta["config"]))
        model.load_state_dict(load_file(str(path)), strict=True)
        return model

    def save(self, path):
        """A pileseg weights file: the tensors under their names, the config as metadata."""
        from safetensors.torch import save_file

        tensors = {k: v.detach().contiguous().float() for k, v in self.state_dict().items()}
        config = {k: v for k, v in self.config.items() if not (k == "fine" and v == 0)}
        save_file(tensors, str(path), metadata={"config": json.dumps(config, separators=(",", ":")), "format": "pt"})
