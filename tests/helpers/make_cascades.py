"""Writes a far field in the cascade format that pipeline/blender/import.py reads (docs/blender.md): OUT/ocean/
cascades.json and ocean_c<C>_<NNNN>.exr, with travelling waves of known shape, for the Blender tests.

    python3 tests/helpers/make_cascades.py CACHE --level Y --fps F --frames N --hole X0 Z0 X1 Z1 \
        --walls X0 Z0 X1 Z1 [--size L ...] [--n N] [--amplitude A]

Cascade c (size L_c, N × N pixels) holds one wave, eta = a cos(k x − ω t) with k = 2π · 2 / L_c along x
(so that it repeats with the tile), ω from deep-water dispersion, choppy displacement Dx = −a sin(k x − ω t)
and Dz = 0, and A = dDx/dx = −a k cos(k x − ω t), sampled at world x = i L / N (column i). The EXRs are
single-part, scanline, uncompressed, half-float RGBA, written here by hand (a few lines of the OpenEXR
layout) so that the tests need no EXR library: row j from the bottom is z = j L / N.
"""

import argparse
import json
import math
import os
import struct

import numpy as np


def attribute(name, kind, value):
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value


def write_exr(path, rgba):
    """rgba: (N rows from the BOTTOM, M columns, 4) floats, written as half R G B A."""
    h, w, _ = rgba.shape
    channels = b"".join(n.encode() + b"\0" + struct.pack("<iBBBBii", 1, 0, 0, 0, 0, 1, 1) for n in "ABGR") + b"\0"
    box = struct.pack("<iiii", 0, 0, w - 1, h - 1)
    header = b"".join([
        attribute("channels", "chlist", channels),
        attribute("compression", "compression", b"\0"),
        attribute("dataWindow", "box2i", box),
        attribute("displayWindow", "box2i", box),
        attribute("lineOrder", "lineOrder", b"\0"),
        attribute("pixelAspectRatio", "float", struct.pack("<f", 1.0)),
        attribute("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0)),
        attribute("screenWindowWidth", "float", struct.pack("<f", 1.0)),
    ]) + b"\0"
    start = 8 + len(header) + 8 * h
    line = 8 + 4 * 2 * w
    offsets = struct.pack(f"<{h}Q", *[start + y * line for y in range(h)])
    top_first = rgba[::-1].astype("<f2")  # scanline 0 is the top row
    lines = b"".join(
        struct.pack("<ii", y, 4 * 2 * w) + b"".join(top_first[y, :, c].tobytes() for c in (3, 2, 1, 0))
        for y in range(h)
    )
    with open(path + ".tmp", "wb") as f:
        f.write(struct.pack("<ii", 20000630, 2) + header + offsets + lines)
    os.replace(path + ".tmp", path)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("cache")
    p.add_argument("--level", type=float, required=True)
    p.add_argument("--fps", type=float, required=True)
    p.add_argument("--frames", type=int, required=True)
    p.add_argument("--hole", type=float, nargs=4, required=True)
    p.add_argument("--walls", type=float, nargs=4, required=True)
    p.add_argument("--size", type=float, nargs="+", default=[12.8, 3.7])
    p.add_argument("--n", type=int, default=64)
    p.add_argument("--amplitude", type=float, default=0.05)
    p.add_argument("--foam-threshold", type=float, default=0.9)
    a = p.parse_args()
    folder = os.path.join(a.cache, "ocean")
    os.makedirs(folder, exist_ok=True)
    hole, walls = a.hole, a.walls
    meta = {
        "format": 1,
        "level": a.level,
        "fps": a.fps,
        "frames": a.frames,
        "centre": [(walls[0] + walls[2]) / 2, (walls[1] + walls[3]) / 2],
        "hole": {"min": hole[:2], "max": hole[2:]},
        "walls": {"min": walls[:2], "max": walls[2:]},
        "foam_threshold": a.foam_threshold,
        "file": "ocean_c{cascade}_{frame:04}.exr",
        "cascades": [{"size": s, "n": a.n} for s in a.size],
    }
    for c, size in enumerate(a.size):
        k = 2 * math.pi * 2 / size
        omega = math.sqrt(9.81 * k)
        amp = a.amplitude / (c + 1)
        x = np.arange(a.n) * size / a.n
        for frame in range(1, a.frames + 1):
            phase = k * x[None, :] - omega * (frame - 1) / a.fps + 0.0 * x[:, None]  # rows: z, columns: x
            rgba = np.stack([-amp * np.sin(phase), amp * np.cos(phase), np.zeros_like(phase),
                             -amp * k * np.cos(phase)], axis=-1)
            write_exr(os.path.join(folder, f"ocean_c{c}_{frame:04d}.exr"), rgba)
    with open(os.path.join(folder, "cascades.json"), "w") as f:
        json.dump(meta, f, indent=1)
    print(f"make_cascades.py: {len(a.size)} cascades × {a.frames} frames in {folder}")


if __name__ == "__main__":
    main()
