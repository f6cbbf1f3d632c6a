"""PyTorch reference timings of bench-unet (benches/README.md, "bench-unet") on this
machine, 2 threads: the same network as tools/golden_unet.py at full width. Prints medians,
to compare with `cargo bench --bench nn` run under the same load.

Run: python3 tools/bench_unet_torch.py
(needs `pip install torch safetensors`: it imports tools/golden_unet.py, which imports
safetensors)
"""
import statistics
import time

import torch

import golden_unet as g

torch.set_num_threads(2)
g.WIDTHS = [16, 32, 64, 128]


def median_time(fn, reps):
    fn()
    times = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    torch.manual_seed(0)
    net = g.BenchUnet()
    opt = torch.optim.Adam(net.parameters(), lr=1e-4)
    x = torch.randn(8, 2, 128, 128)
    y = (torch.rand(8, 2, 128, 128) < 0.3).float()

    def step():
        opt.zero_grad()
        g.weighted_logistic(net(x), y, [10.0, 1.0]).backward()
        opt.step()

    print(f"train_step_b8_128 {median_time(step, 5) * 1e3:.1f} ms")
    with torch.no_grad():
        for name, h, w, reps in [("infer_b1_128", 128, 128, 20), ("infer_b1_256", 256, 256, 10), ("infer_b1_480x640", 480, 640, 5)]:
            xi = torch.randn(1, 2, h, w)
            print(f"{name} {median_time(lambda: net(xi), reps) * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
