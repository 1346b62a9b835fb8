"""Prints, as one JSON line, what a .blend made by pipeline/blender/import.py shows on some frames.

    blender -b scene.blend --python tests/helpers/blend_info.py -- FRAME ...

Per frame: the water objects Cycles would render (name, vertex and face counts, a hash of the vertex
positions, the point attributes `velocity` and `speed` summarised: type, mean velocity, largest speed and
the first vertex's values), the far-field ocean objects likewise (with `foam`, `blend` and `fade`, and
the names of their material's nodes), the static set's objects (material, world bounding box), the whitewater's point clouds (material, point count, radius range,
the `type` values in each), the rigid bodies (world position, first vertex in world coordinates) and the volume file the
sequence points at; plus the scene settings and the camera.
"""

import hashlib
import json
import sys

import bpy
import numpy as np

frames = [int(a) for a in sys.argv[sys.argv.index("--") + 1 :]]
# As render.py does: run the file's hysph text blocks (the streamed water's loader).
for text in bpy.data.texts:
    if text.name.startswith("hysph_"):
        exec(compile(text.as_string(), text.name, "exec"), {"__name__": text.name[:-3]})
scene = bpy.context.scene
info = {
    "blender": bpy.app.version_string,
    "frame_start": scene.frame_start,
    "frame_end": scene.frame_end,
    "fps": scene.render.fps / scene.render.fps_base,
    "engine": scene.render.engine,
    "device": scene.cycles.device,
    "use_denoising": scene.cycles.use_denoising,
    "use_motion_blur": scene.render.use_motion_blur,
    "motion_blur_shutter": scene.render.motion_blur_shutter,
    "text_blocks": len(bpy.data.texts),
    "frames": {},
}
cam = scene.camera
info["camera"] = {
    "sensor_fit": cam.data.sensor_fit,
    "angle_y_deg": cam.data.angle_y * 180 / 3.141592653589793,
    "world_position": list(cam.matrix_world.translation),
}


def attributes(mesh, names=(("velocity", "vector", 3), ("speed", "value", 1))):
    """The mesh's `velocity` and `speed` (or `names`) point attributes, summarised."""
    out = {}
    for name, field, width in names:
        a = mesh.attributes.get(name)
        if a is None:
            continue
        values = np.empty(width * len(a.data), np.float32)
        a.data.foreach_get(field, values)
        values = values.reshape(-1, width).astype(np.float64)
        out[name] = {
            "type": a.data_type,
            "domain": a.domain,
            "mean": values.mean(axis=0).tolist() if len(values) else None,
            "max": float(np.abs(values).max()) if len(values) else 0.0,
            "min": float(values.min()) if len(values) else 0.0,
            "first": values[0].tolist() if len(values) else None,
        }
    return out


def radii(cloud):
    """[smallest, largest] sphere radius of a point cloud."""
    r = np.empty(len(cloud.points), np.float32)
    cloud.attributes["radius"].data.foreach_get("value", r)
    return [float(r.min()), float(r.max())] if len(r) else None


def types(cloud):
    """The sorted distinct values of a point cloud's `type` attribute (0 spray, 1 foam, 2 bubble)."""
    a = cloud.attributes.get("type")
    if a is None:
        return None
    t = np.empty(len(a.data), np.int32)
    a.data.foreach_get("value", t)
    return sorted(int(v) for v in np.unique(t))


# The static set (floor, obstacles, boundary meshes, domes): vertex and face counts, material and the
# world-space bounding box.
info["set"] = []
for obj in bpy.data.collections["set"].objects if bpy.data.collections.get("set") else []:
    world = np.array([list(obj.matrix_world @ v.co) for v in obj.data.vertices])
    info["set"].append({
        "name": obj.name,
        "vertices": len(obj.data.vertices),
        "faces": len(obj.data.polygons),
        "material": obj.data.materials[0].name if obj.data.materials else None,
        "world_min": world.min(axis=0).tolist(),
        "world_max": world.max(axis=0).tolist(),
    })

water = bpy.data.collections.get("water")
vol = bpy.data.objects.get("fluid_volume")
for f in frames:
    scene.frame_set(f)
    shown = []
    for obj in water.objects if water else []:
        if obj.hide_render:
            continue
        co = np.empty(3 * len(obj.data.vertices), np.float32)
        obj.data.vertices.foreach_get("co", co)
        shown.append({
            "name": obj.name,
            "mesh": obj.data.name,
            "vertices": len(obj.data.vertices),
            "faces": len(obj.data.polygons),
            "smooth": all(p.use_smooth for p in obj.data.polygons),
            "material": obj.data.materials[0].name if obj.data.materials else None,
            "hash": hashlib.blake2b(co.tobytes(), digest_size=8).hexdigest(),
            "attributes": attributes(obj.data),
        })
    entry = {"water": shown}
    ocean = bpy.data.collections.get("ocean")
    entry["ocean"] = [
        {
            "name": obj.name,
            "mesh": obj.data.name,
            "vertices": len(obj.data.vertices),
            "faces": len(obj.data.polygons),
            "material": obj.data.materials[0].name if obj.data.materials else None,
            "nodes": sorted(n.name for n in obj.data.materials[0].node_tree.nodes) if obj.data.materials else [],
            "attributes": attributes(obj.data, tuple((a, "value", 1) for a in ("foam", "blend", "fade"))),
        }
        for obj in (ocean.objects if ocean else [])
        if not obj.hide_render
    ]
    # The whitewater as Cycles sees it: the point clouds its Geometry Nodes modifier makes (instances).
    depsgraph = bpy.context.evaluated_depsgraph_get()
    entry["whitewater"] = sorted(
        (
            {
                "material": inst.object.data.materials[0].name if inst.object.data.materials else None,
                "points": len(inst.object.data.points),
                "radius": radii(inst.object.data),
                "types": types(inst.object.data),
            }
            for inst in depsgraph.object_instances
            if inst.object.name == "whitewater" and inst.object.type == "POINTCLOUD"
        ),
        key=lambda c: str(c["material"]),
    )
    bodies = bpy.data.collections.get("bodies")
    entry["bodies"] = [
        {
            "name": obj.name,
            "vertices": len(obj.data.vertices),
            "world_position": list(obj.matrix_world.translation),
            "world_vertex0": list(obj.matrix_world @ obj.data.vertices[0].co),
        }
        for obj in (bodies.objects if bodies else [])
    ]
    if vol:
        depsgraph = bpy.context.evaluated_depsgraph_get()
        v = vol.evaluated_get(depsgraph).data
        v.grids.load()
        entry["volume"] = {
            "file": bpy.path.abspath(v.grids.frame_filepath),
            "grids": sorted(g.name for g in v.grids),
            "is_sequence": vol.data.is_sequence,
        }
    info["frames"][str(f)] = entry
print("BLEND_INFO " + json.dumps(info))
