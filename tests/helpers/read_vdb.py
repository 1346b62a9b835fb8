#!/usr/bin/python3
"""An outside client for hysph's VDB files: reads a .vdb with pyopenvdb (Debian python3-openvdb, not our code)
and prints JSON: per grid its name, class, value type, voxel size, world position of voxel (0, 0, 0),
background, active voxel count, the sum of the active values (scalar grids), and the value and active state at the probed voxels.

Usage: read_vdb.py FILE.vdb PROBES_JSON, where PROBES_JSON maps grid names to lists of [i, j, k]."""
import json
import sys

import pyopenvdb as vdb


def plain(v):
    return list(v) if isinstance(v, tuple) else v


def active_sum(g):
    """The sum of a scalar grid's active values (tiles counted by their voxels); None for vector grids."""
    total = 0.0
    for item in g.citerOnValues():
        if isinstance(item.value, tuple):
            return None
        total += item.value * item.count
    return total


def main(path, probes):
    grids, file_meta = vdb.readAll(path)
    out = {"file_metadata": {k: str(v) for k, v in file_meta.items()}, "grids": []}
    for g in grids:
        acc = g.getConstAccessor()
        values = []
        for ijk in probes.get(g.name, []):
            value, active = acc.probeValue(tuple(ijk))
            values.append({"ijk": ijk, "value": plain(value), "active": bool(active)})
        out["grids"].append({
            "name": g.name,
            "class": str(g.gridClass),
            "type": g.valueTypeName,
            "voxel_size": list(g.transform.voxelSize()),
            "origin": list(g.transform.indexToWorld((0, 0, 0))),
            "background": plain(g.background),
            "active_voxels": g.activeVoxelCount(),
            "active_sum": active_sum(g),
            "probes": values,
        })
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1], json.loads(sys.argv[2]))
