"""The dgtrain model and step in Python PyTorch (Debian python3-torch 1.13), for bench_train.

Same architecture, batch, optimiser and malloc/thread settings as bench/bench_train.cpp.
Prints one JSON line: {"risk_ms": ..., "nirm_ms": ...} (median step time, milliseconds).
Run with /usr/bin/python3 (the interpreter that sees python3-torch).
"""
import argparse
import ctypes
import json
import math
import time

# Same as dgkit::train::init_runtime: keep freed memory (page faults are expensive here).
try:
    libc = ctypes.CDLL("libc.so.6")
    libc.mallopt(-4, 0)   # M_MMAP_MAX
    libc.mallopt(-1, -1)  # M_TRIM_THRESHOLD
except OSError:
    pass

import torch  # noqa: E402


class Encoder(torch.nn.Module):
    def __init__(self, channels, fc, out):
        super().__init__()
        layers, c_in = [], 6
        for c in channels:
            layers += [torch.nn.Conv2d(c_in, c, 3, padding=1, bias=False), torch.nn.BatchNorm2d(c),
                       torch.nn.ReLU(), torch.nn.MaxPool2d(2)]
            c_in = c
        self.trunk = torch.nn.Sequential(*layers)
        self.fc1 = torch.nn.Linear(c_in + 1, fc)
        self.fc2 = torch.nn.Linear(fc, out)

    def forward(self, img, v):
        f = self.trunk(img).mean((2, 3))
        return self.fc2(torch.relu(self.fc1(torch.cat([f, (v / 10.0).unsqueeze(1)], 1))))


class Decoder(torch.nn.Module):
    def __init__(self, latent, width):
        super().__init__()
        self.l1 = torch.nn.Linear(latent + 2, width)
        self.l2 = torch.nn.Linear(width, width)
        self.l3 = torch.nn.Linear(width, width)
        self.l4 = torch.nn.Linear(width, width // 2)
        self.out = torch.nn.Linear(width // 2, 2)

    def forward(self, t, z, v):
        b, k = t.shape
        h = torch.cat([(t / 3.0).unsqueeze(2), z.unsqueeze(1).expand(b, k, z.shape[1]),
                       (v / 10.0).view(b, 1, 1).expand(b, k, 1)], 2)
        lr = torch.nn.functional.leaky_relu
        h = lr(self.l1(h), 0.01)
        h = lr(self.l2(h), 0.01)
        h = lr(self.l3(h), 0.01)
        return self.out(torch.cos(self.l4(h))) * 25.0


def risk(pred, truth, heading, alpha=5.0, dist=25.0):
    e = (pred - truth) / dist
    c, s = torch.cos(heading), torch.sin(heading)
    lon = e[..., 0] * c + e[..., 1] * s
    lat = -e[..., 0] * s + e[..., 1] * c
    return (lon * lon + alpha * lat * lat).mean()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--height", type=int, default=200)
    ap.add_argument("--width", type=int, default=400)
    ap.add_argument("--channels", default="64,128,256,64")
    ap.add_argument("--fc", type=int, default=256)
    ap.add_argument("--decoder-width", type=int, default=512)
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(0)
    enc = Encoder([int(c) for c in a.channels.split(",")], a.fc, 64)
    dec = Decoder(64, a.decoder_width)
    opt = torch.optim.Adam(list(enc.parameters()) + list(dec.parameters()), lr=3e-4)
    img = torch.rand(a.batch, 6, a.height, a.width)
    v = torch.rand(a.batch) * 10
    t = torch.linspace(3.0 / 16, 3.0, 16).unsqueeze(0).expand(a.batch, 16)
    y = torch.randn(a.batch, 16, 2) * 5
    head = torch.randn(a.batch, 16) * 0.1
    dparams = list(dec.parameters())
    out = {}
    for mode in ("risk", "nirm"):
        times = []
        for i in range(a.steps + 1):
            t0 = time.perf_counter()
            r = risk(dec(t, enc(img, v), v), y, head)
            loss = r
            if mode == "nirm":
                g = torch.autograd.grad(r, dparams, create_graph=True)
                loss = r + sum((x * x).sum() for x in g)
            opt.zero_grad()
            loss.backward()
            opt.step()
            if i > 0:
                times.append(time.perf_counter() - t0)
        times.sort()
        out[mode + "_ms"] = 1e3 * times[len(times) // 2]
    assert math.isfinite(out["risk_ms"])
    print(json.dumps(out))


if __name__ == "__main__":
    main()
