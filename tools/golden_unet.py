"""Golden files for tests/nn_golden.rs: the bench-unet network in PyTorch.

Writes, under tests/golden/:
  unet_weights.safetensors   the initial weights (state_dict names), config in metadata
  unet_expected.safetensors  input, targets, logits, loss, the gradient of every
                             parameter ("grad.<name>"), and every parameter after two Adam
                             steps on the same batch ("adam2.<name>")

The input is reduced to 1x2x32x32 and the widths to 4-8-16-32 (same structure) to keep
the files small. Loss: the weighted logistic
loss of Grard et al. (2018), lambda 10 on channel 0 (contours), 1 on channel 1 (mask),
summed over pixels, averaged over the batch.

Run: python3 tools/golden_unet.py   (needs `pip install torch safetensors`)
"""
import json
import os

import torch
import torch.nn as nn
import torch.nn.functional as F
from safetensors.torch import save_file

torch.manual_seed(0)
torch.set_num_threads(1)
WIDTHS = [4, 8, 16, 32]  # bench-unet is [16, 32, 64, 128]; reduced to keep the files small
ADAM_LR = 1e-3  # larger than the bench's 1e-4 so that two steps move the weights visibly


def double_conv(cin, cout):
    return nn.Sequential(nn.Conv2d(cin, cout, 3, padding=1), nn.ReLU(), nn.Conv2d(cout, cout, 3, padding=1), nn.ReLU())


class Up(nn.Module):
    def __init__(self, cin, cout):
        super().__init__()
        self.up = nn.ConvTranspose2d(cin, cout, 2, stride=2)
        self.conv = double_conv(2 * cout, cout)

    def forward(self, x, skip):
        return self.conv(torch.cat([self.up(x), skip], dim=1))


class BenchUnet(nn.Module):
    def __init__(self):
        super().__init__()
        w = WIDTHS
        self.enc1, self.enc2 = double_conv(2, w[0]), double_conv(w[0], w[1])
        self.enc3, self.enc4 = double_conv(w[1], w[2]), double_conv(w[2], w[3])
        self.up3, self.up2, self.up1 = Up(w[3], w[2]), Up(w[2], w[1]), Up(w[1], w[0])
        self.head = nn.Conv2d(w[0], 2, 1)

    def forward(self, x):
        e1 = self.enc1(x)
        e2 = self.enc2(F.max_pool2d(e1, 2))
        e3 = self.enc3(F.max_pool2d(e2, 2))
        e4 = self.enc4(F.max_pool2d(e3, 2))
        return self.head(self.up1(self.up2(self.up3(e4, e3), e2), e1))


def weighted_logistic(logits, targets, lambdas):
    lam = torch.tensor(lambdas, dtype=logits.dtype).view(1, -1, 1, 1)
    # -[(1-Y) log(1-sigmoid(X)) + lam Y log sigmoid(X)] = (1-Y) softplus(X) + lam Y softplus(-X)
    per_pixel = (1 - targets) * F.softplus(logits) + lam * targets * F.softplus(-logits)
    return per_pixel.sum() / logits.shape[0]


def main():
    out_dir = os.path.join(os.path.dirname(__file__), "..", "tests", "golden")
    os.makedirs(out_dir, exist_ok=True)
    net = BenchUnet()
    config = json.dumps({"in_channels": 2, "out_channels": 2, "widths": WIDTHS}, separators=(",", ":"))
    state = {k: v.detach().contiguous() for k, v in net.state_dict().items()}
    save_file(state, os.path.join(out_dir, "unet_weights.safetensors"), metadata={"config": config, "format": "pt"})

    x = torch.randn(1, 2, 32, 32)
    targets = (torch.rand(1, 2, 32, 32) > 0.7).float()
    logits = net(x)
    loss = weighted_logistic(logits, targets, [10.0, 1.0])
    loss.backward()
    expected = {"input": x, "targets": targets, "logits": logits.detach(), "loss": loss.detach().reshape(1)}
    for name, p in net.named_parameters():
        expected["grad." + name] = p.grad.detach().clone()

    opt = torch.optim.Adam(net.parameters(), lr=ADAM_LR)
    opt.step()
    for _ in range(1):
        opt.zero_grad()
        weighted_logistic(net(x), targets, [10.0, 1.0]).backward()
        opt.step()
    for name, p in net.named_parameters():
        expected["adam2." + name] = p.detach().clone()
    expected = {k: v.contiguous() for k, v in expected.items()}
    save_file(expected, os.path.join(out_dir, "unet_expected.safetensors"), metadata={"adam_lr": str(ADAM_LR)})


if __name__ == "__main__":
    main()
