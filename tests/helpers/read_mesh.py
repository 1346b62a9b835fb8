#!/usr/bin/env python3
"""An outside client for hysph's surface meshes: reads a PLY with the plyfile package (not our code) and prints
as JSON the format, vertex and face counts, vertex property names, whether every face is a triangle, how
many undirected edges are not shared by exactly two faces, the enclosed volume (divergence theorem), the
first vertex and the vertices' centroid; with the velocity properties vx vy vz speed also the largest
speed, the largest |speed − |(vx, vy, vz)||, the mean velocity, the first vertex's vx vy vz speed and whether
every value is finite."""
import math
import json
import sys
from collections import Counter

from plyfile import PlyData


def main(path):
    ply = PlyData.read(path)
    vertex = ply["vertex"]
    faces = [list(f) for f in ply["face"].data["vertex_indices"]]
    xyz = [tuple(float(c) for c in p) for p in zip(vertex["x"], vertex["y"], vertex["z"])]
    edges = Counter()
    volume = 0.0
    for f in faces:
        for k in range(len(f)):
            a, b = f[k], f[(k + 1) % len(f)]
            edges[(min(a, b), max(a, b))] += 1
        if len(f) == 3:
            (ax, ay, az), (bx, by, bz), (cx, cy, cz) = (xyz[i] for i in f)
            volume += (ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)) / 6.0
    names = [p.name for p in vertex.properties]
    velocity = {}
    if all(c in names for c in ("vx", "vy", "vz", "speed")):
        v = [tuple(float(c) for c in p) for p in zip(vertex["vx"], vertex["vy"], vertex["vz"])]
        speed = [float(s) for s in vertex["speed"]]
        velocity = {
            "max_speed": max(speed, default=0.0),
            "speed_mismatch": max((abs(s - math.sqrt(sum(c * c for c in u))) for s, u in zip(speed, v)), default=0.0),
            "mean_velocity": [sum(u[a] for u in v) / len(v) for a in range(3)] if v else None,
            "velocity0": list(v[0]) + [speed[0]] if v else None,
            "velocity_finite": all(math.isfinite(c) for u in v for c in u) and all(map(math.isfinite, speed)),
        }
    print(json.dumps({
        **velocity,
        "format": ply.header.split("\n")[1].strip(),
        "vertices": vertex.count,
        "faces": len(faces),
        "properties": [p.name for p in vertex.properties],
        "triangles_only": all(len(f) == 3 for f in faces),
        "bad_edges": sum(1 for n in edges.values() if n != 2),
        "volume": float(volume),
        "vertex0": list(xyz[0]) if xyz else None,
        "centroid": [sum(p[a] for p in xyz) / len(xyz) for a in range(3)] if xyz else None,
    }))


if __name__ == "__main__":
    main(sys.argv[1])
