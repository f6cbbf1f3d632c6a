#!/usr/bin/env python3
"""Writes tests/golden/conv2d_torch.json: conv2d forward/backward cases and one bilinear x2
upsampling computed by PyTorch (CPU, float32), read by tests/tensor_golden.rs.

Run: python3 tools/golden_conv.py   (needs `pip install torch`)
Inputs come from a seeded torch.Generator; the upstream gradient is random, not ones.
"""
import json
import os

import torch
import torch.nn.functional as F

gen = torch.Generator().manual_seed(20261214)


def rnd(*shape):
    return (torch.rand(*shape, generator=gen) * 2 - 1).float()


def flat(t):
    return [float(v) for v in t.detach().reshape(-1).tolist()]


def conv_case(name, n, cin, cout, h, w, k, stride, padding, dilation):
    x = rnd(n, cin, h, w).requires_grad_(True)
    wt = rnd(cout, cin, k, k).requires_grad_(True)
    b = rnd(cout).requires_grad_(True)
    y = F.conv2d(x, wt, b, stride=stride, padding=padding, dilation=dilation)
    up = rnd(*y.shape)
    y.backward(up)
    return {
        "name": name, "stride": list(stride), "padding": list(padding), "dilation": list(dilation),
        "input_shape": list(x.shape), "weight_shape": list(wt.shape), "output_shape": list(y.shape),
        "input": flat(x), "weight": flat(wt), "bias": flat(b), "output": flat(y),
        "grad_output": flat(up), "grad_input": flat(x.grad), "grad_weight": flat(wt.grad),
        "grad_bias": flat(b.grad),
    }


def main():
    cases = [
        conv_case("strided_dilated", 2, 3, 4, 7, 6, 3, (2, 1), (1, 2), (1, 2)),
        conv_case("same3x3_8ch", 1, 8, 8, 7, 9, 3, (1, 1), (1, 1), (1, 1)),
    ]
    x = rnd(1, 2, 3, 4)
    up = F.interpolate(x, scale_factor=2, mode="bilinear", align_corners=False)
    bilinear = {"input_shape": list(x.shape), "input": flat(x), "output": flat(up)}
    out = {"torch": torch.__version__, "conv2d": cases, "bilinear2x": bilinear}
    path = os.path.join(os.path.dirname(__file__), "..", "tests", "golden", "conv2d_torch.json")
    with open(path, "w") as f:
        json.dump(out, f)
        f.write("\n")


if __name__ == "__main__":
    main()
