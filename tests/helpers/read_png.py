#!/usr/bin/env python3
"""An outside reader for hysph's PNGs, with the Python standard library only (struct, zlib): checks the
signature and every chunk's CRC, reads IHDR, inflates the IDAT stream, undoes the five PNG row filters of an
8-bit RGB or RGBA non-interlaced image and writes the raw RGB rows to OUT_RAW. Prints JSON with the header
fields, the chunk types, the pixel count and the variance of the grey level."""
import json
import struct
import sys
import zlib


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    if pa <= pb and pa <= pc:
        return a
    return b if pb <= pc else c


def main(path, out_raw):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG signature"
    pos, chunks, idat, ihdr = 8, [], b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        (crc,) = struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])
        assert zlib.crc32(kind + body) & 0xFFFFFFFF == crc, "bad CRC in " + kind.decode()
        chunks.append(kind.decode())
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    assert chunks[0] == "IHDR" and chunks[-1] == "IEND", chunks
    width, height, depth, colour, _comp, _filt, interlace = ihdr
    assert depth == 8 and colour in (2, 6) and interlace == 0, ihdr
    bpp = 3 if colour == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * bpp
    assert len(raw) == height * (stride + 1), "IDAT holds %d bytes" % len(raw)
    prev = bytearray(stride)
    out = bytearray()
    for y in range(height):
        ftype = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            pred = [0, a, b, (a + b) // 2, paeth(a, b, c)][ftype]
            line[i] = (line[i] + pred) & 0xFF
        for x in range(width):
            out += line[x * bpp:x * bpp + 3]
        prev = line
    open(out_raw, "wb").write(out)
    n = width * height
    grey = [(out[3 * k] + out[3 * k + 1] + out[3 * k + 2]) / 3.0 for k in range(n)]
    mean = sum(grey) / n
    var = sum((g - mean) ** 2 for g in grey) / n
    print(json.dumps({"width": width, "height": height, "bit_depth": depth, "colour_type": colour,
                      "chunks": chunks, "pixels": n, "grey_variance": var}))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
