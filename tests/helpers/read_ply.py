#!/usr/bin/env python3
"""An outside client for hysph's particle frames: reads a PLY with the plyfile package (not our code) and
prints what it found as JSON: format, element count, property names and types, and every vertex row."""
import json
import sys

from plyfile import PlyData


def main(path):
    ply = PlyData.read(path)
    vertex = ply["vertex"]
    props = [(p.name, str(p.val_dtype)) for p in vertex.properties]
    rows = [[float(v) for v in row] for row in vertex.data]
    print(json.dumps({
        "format": ply.header.split("\n")[1].strip(),
        "count": vertex.count,
        "properties": props,
        "rows": rows,
    }))


if __name__ == "__main__":
    main(sys.argv[1])
