"""The dgtrain model and step in Python PyTorch (Debian python3-torch 1.13), for bench_train.

Same architecture, batch, optimiser and malloc/thread settings as bench/bench_train.cpp.
Prints one JSON line: {"risk_ms": ..., "nirm_ms": ..., "peak_rss_mb": ...} (median step time,
milliseconds; peak resident memory of this process).
Run with /usr/bin/python3 (the interpreter that sees python3-torch).
"""
import argparse
import ctypes
import json
import math
import resource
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
    """The authors' EncoderWithV: conv k/s (padding k//2) -> norm -> LeakyReLU -> max-pool per
    block, the last block conv -> LeakyReLU; flatten; the kinematic inputs (the speed, or the
    speed and the recent history); Linear -> LeakyReLU -> Linear. norm: batch (the authors'),
    group (8 groups where the channels divide, else 1: dgtrain's rule) or none."""

    def __init__(self, channels, kernels, strides, height, width, fc, out, kin_inputs=1, norm="batch"):
        super().__init__()
        layers, c_in, h, w = [], 6, height, width
        for i, (c, k, s) in enumerate(zip(channels, kernels, strides)):
            last = i + 1 == len(channels)
            layers.append(torch.nn.Conv2d(c_in, c, k, stride=s, padding=k // 2))
            h, w = (h + 2 * (k // 2) - k) // s + 1, (w + 2 * (k // 2) - k) // s + 1
            if not last:
                if norm == "batch":
                    layers.append(torch.nn.BatchNorm2d(c))
                elif norm == "group":
                    layers.append(torch.nn.GroupNorm(8 if c % 8 == 0 else 1, c))
                layers += [torch.nn.LeakyReLU(0.01), torch.nn.MaxPool2d(2)]
                h, w = h // 2, w // 2
            else:
                layers.append(torch.nn.LeakyReLU(0.01))
            c_in = c
        self.trunk = torch.nn.Sequential(*layers)
        self.fc1 = torch.nn.Linear(c_in * h * w + kin_inputs, fc)
        self.fc2 = torch.nn.Linear(fc, out)

    def forward(self, img, kin):
        f = self.trunk(img).flatten(1)
        h = torch.cat([f, (kin if kin.dim() == 2 else kin.unsqueeze(1)) / 10.0], 1)
        return self.fc2(torch.nn.functional.leaky_relu(self.fc1(h), 0.01))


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
    ap.add_argument("--kernels", default="5,5,3,3")
    ap.add_argument("--strides", default="3,4,2,2")
    ap.add_argument("--fc", type=int, default=256)
    ap.add_argument("--decoder-width", type=int, default=512)
    ap.add_argument("--kinematic-inputs", type=int, default=1)
    ap.add_argument("--norm", choices=("batch", "group", "none"), default="batch")
    ap.add_argument("--channels-last", action="store_true", help="the trunk in NHWC (as dgtrain's with batch norm)")
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(0)
    ints = lambda text: [int(c) for c in text.split(",")]  # noqa: E731
    enc = Encoder(ints(a.channels), ints(a.kernels), ints(a.strides), a.height, a.width, a.fc, 64,
                  a.kinematic_inputs, a.norm)
    dec = Decoder(64, a.decoder_width)
    opt = torch.optim.Adam(list(enc.parameters()) + list(dec.parameters()), lr=3e-4)
    img = torch.rand(a.batch, 6, a.height, a.width)
    if a.channels_last:
        enc = enc.to(memory_format=torch.channels_last)
        img = img.contiguous(memory_format=torch.channels_last)
    kin = torch.rand(a.batch) * 10 if a.kinematic_inputs == 1 else torch.rand(a.batch, a.kinematic_inputs) * 10
    v = kin if kin.dim() == 1 else kin[:, 0]
    t = torch.linspace(3.0 / 16, 3.0, 16).unsqueeze(0).expand(a.batch, 16)
    y = torch.randn(a.batch, 16, 2) * 5
    head = torch.randn(a.batch, 16) * 0.1
    dparams = list(dec.parameters())
    out = {}
    for mode in ("risk", "nirm"):
        times = []
        for i in range(a.steps + 1):
            t0 = time.perf_counter()
            r = risk(dec(t, enc(img, kin), v), y, head)
            loss = r
            if mode == "nirm":
                g = torch.autograd.grad(r, dparams, create_graph=True)
                loss = r + sum((x * x).mean() for x in g)  # dgtrain's penalty_norm "mean"
            opt.zero_grad()
            loss.backward()
            opt.step()
            if i > 0:
                times.append(time.perf_counter() - t0)
        times.sort()
        out[mode + "_ms"] = 1e3 * times[len(times) // 2]
    assert math.isfinite(out["risk_ms"])
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(json.dumps(out))


if __name__ == "__main__":
    main()
