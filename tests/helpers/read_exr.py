#!/usr/bin/env python3
"""An outside client for hysph's ocean displacement maps: reads an OpenEXR file with the OpenEXR package (not
our code) and prints as JSON its size, channel names and types, compression, its comment, and the RGBA values
of the pixels asked for, each given as grid point "i,j" (column i, row j counted from the bottom).

    python3 tests/helpers/read_exr.py FILE.exr I,J ...
"""
import json
import sys

import OpenEXR


def main(argv):
    path, points = argv[1], argv[2:]
    with OpenEXR.File(path) as f:
        header = f.header()
        channels = f.channels()
        rgba = channels["RGBA"].pixels
        h, w = rgba.shape[0], rgba.shape[1]
        values = {}
        for p in points:
            i, j = (int(v) for v in p.split(","))
            values[p] = [float(v) for v in rgba[h - 1 - j, i]]
        print(json.dumps({
            "width": w,
            "height": h,
            "channels": sorted(channels.keys()),
            "dtype": str(rgba.dtype),
            "compression": str(header["compression"]),
            "comment": str(header.get("comments", "")),
            "values": values,
        }))


if __name__ == "__main__":
    main(sys.argv)
