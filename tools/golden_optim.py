"""Golden file for tests/nn_optim.rs: torch.optim update traces on a small tensor.

Three steps of fixed gradients g[0..3] applied to p0 by SGD (momentum, dampening, weight
decay), SGD Nesterov, Adam with L2 weight decay and AdamW; and clip_grad_norm_ of two
gradient tensors. Writes tests/golden/optim_expected.safetensors.
Run: python3 tools/golden_optim.py   (needs `pip install torch safetensors`)
"""
import os

import torch
from safetensors.torch import save_file

torch.manual_seed(1)
P0 = torch.randn(7)
GRADS = torch.randn(3, 7)
CASES = {
    "sgd": lambda p: torch.optim.SGD([p], lr=0.1, momentum=0.9, dampening=0.1, weight_decay=0.01),
    "nesterov": lambda p: torch.optim.SGD([p], lr=0.1, momentum=0.9, nesterov=True, weight_decay=0.01),
    "adam_l2": lambda p: torch.optim.Adam([p], lr=0.01, weight_decay=0.1),
    "adamw": lambda p: torch.optim.AdamW([p], lr=0.01, weight_decay=0.1),
}


def main():
    out = {"p0": P0, "grads": GRADS}
    for name, make in CASES.items():
        p = P0.clone().requires_grad_(True)
        opt = make(p)
        for g in GRADS:
            p.grad = g.clone()
            opt.step()
        out[name] = p.detach().clone()
    a, b = torch.nn.Parameter(torch.zeros(7)), torch.nn.Parameter(torch.zeros(3))
    a.grad, b.grad = GRADS[0].clone() * 3, torch.tensor([1.0, -2.0, 0.5])
    out["clip_norm"] = torch.nn.utils.clip_grad_norm_([a, b], max_norm=1.5).reshape(1)
    out["clip_a"], out["clip_b"] = a.grad.clone(), b.grad.clone()
    path = os.path.join(os.path.dirname(__file__), "..", "tests", "golden", "optim_expected.safetensors")
    save_file({k: v.contiguous() for k, v in out.items()}, path)


if __name__ == "__main__":
    main()
