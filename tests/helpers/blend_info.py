"""Prints, as one JSON line, what a .blend made by pipeline/blender/import.py shows on some frames, opened in a
fresh bpy process with the file's scripts disabled (nothing in the .blend runs).

    target/blender-venv/bin/python tests/helpers/blend_info.py BLEND FRAME ...

Per frame, as Cycles would see it (the evaluated depsgraph): the water objects (vertex and face counts, the
first vertex, the bounds of the vertices in the object's own (hysph's) coordinates, a hash of the vertex
positions, smoothness, material, the point attributes `velocity`, `speed`, `fade` and `foam` summarised: type, mean, largest, first), the far-field objects likewise (with `foam`, `blend`, `fade`,
`jacobian` and the names of their material's nodes), the whitewater's point clouds (material, point count,
radius range, the `type` values in each), the rigid bodies (world position, first vertex in world
coordinates) and the volume file the sequence points at; the static set's objects (material, world bounding
box); the scene settings (denoising, motion blur, sky, sun), the camera, and the text blocks and handlers.
"""

import hashlib
import json
import sys

import bpy
import numpy as np

args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
blend, frames = args[0], [int(a) for a in args[1:]]
bpy.context.preferences.filepaths.use_scripts_auto_execute = False
bpy.ops.wm.open_mainfile(filepath=blend, load_ui=False, use_scripts=False)
scene = bpy.context.scene
world_nodes = scene.world.node_tree.nodes if scene.world and scene.world.node_tree else []
sky = next((n for n in world_nodes if n.type == "TEX_SKY"), None)
sun = bpy.data.objects.get("sun")
info = {
    "blender": bpy.app.version_string,
    "frame_start": scene.frame_start,
    "frame_end": scene.frame_end,
    "frame_step": scene.frame_step,
    "fps": scene.render.fps / scene.render.fps_base,
    "engine": scene.render.engine,
    "device": scene.cycles.device,
    "use_denoising": scene.cycles.use_denoising,
    "denoiser": scene.cycles.denoiser,
    "use_motion_blur": scene.render.use_motion_blur,
    "motion_blur_shutter": scene.render.motion_blur_shutter,
    "text_blocks": len(bpy.data.texts),
    "frame_change_handlers": len(bpy.app.handlers.frame_change_pre) + len(bpy.app.handlers.frame_change_post),
    "sky": {"type": sky.sky_type, "sun_elevation": sky.sun_elevation, "sun_rotation": sky.sun_rotation}
    if sky else None,
    "sun_direction": list(sun.matrix_world.to_quaternion() @ __import__("mathutils").Vector((0, 0, 1)))
    if sun else None,
    "frames": {},
}
cam = scene.camera
info["camera"] = {
    "sensor_fit": cam.data.sensor_fit,
    "angle_y_deg": cam.data.angle_y * 180 / 3.141592653589793,
    "world_position": list(cam.matrix_world.translation),
    "dof": cam.data.dof.use_dof,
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


def mesh_entry(obj, depsgraph, names=(("velocity", "vector", 3), ("speed", "value", 1))):
    """An object's evaluated mesh (what its geometry nodes made on this frame)."""
    mesh = obj.evaluated_get(depsgraph).to_mesh()
    co = np.empty(3 * len(mesh.vertices), np.float32)
    mesh.vertices.foreach_get("co", co)
    material = mesh.materials[0] if len(mesh.materials) and mesh.materials[0] else None
    entry = {
        "name": obj.name,
        "vertices": len(mesh.vertices),
        "faces": len(mesh.polygons),
        "vertex0": co[:3].tolist() if len(co) else None,
        "local_min": co.reshape(-1, 3).min(axis=0).tolist() if len(co) else None,
        "local_max": co.reshape(-1, 3).max(axis=0).tolist() if len(co) else None,
        "smooth": all(p.use_smooth for p in mesh.polygons),
        "material": material.name if material else None,
        "nodes": sorted(n.name for n in material.node_tree.nodes) if material else [],
        "hash": hashlib.blake2b(co.tobytes(), digest_size=8).hexdigest(),
        "attributes": attributes(mesh, names),
    }
    obj.evaluated_get(depsgraph).to_mesh_clear()
    return entry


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

vol = bpy.data.objects.get("fluid_volume")
ocean_attributes = (
    tuple((a, "value", 1) for a in ("foam", "blend", "fade", "jacobian")) + (("velocity", "vector", 3),)
)
for f in frames:
    scene.frame_set(f)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    entry = {}
    water_attributes = (("velocity", "vector", 3), ("speed", "value", 1), ("fade", "value", 1), ("foam", "value", 1))
    for name, names in (("water", water_attributes), ("ocean", ocean_attributes)):
        coll = bpy.data.collections.get(name)
        entry[name] = [
            mesh_entry(obj, depsgraph, names)
            for obj in (coll.objects if coll else [])
            if not obj.hide_render
        ]
    # The whitewater as Cycles sees it: the point clouds its Geometry Nodes modifier makes (instances).
    entry["whitewater"] = sorted(
        (
            {
                "material": inst.object.data.materials[0].name if inst.object.data.materials else None,
                "points": len(inst.object.data.points),
                "radius": radii(inst.object.data),
                "types": types(inst.object.data),
                "has_velocity": "velocity" in inst.object.data.attributes,
            }
            for inst in depsgraph.object_instances
            if inst.object.name == "whitewater" and inst.object.type == "POINTCLOUD"
        ),
        key=lambda c: str(c["material"]),
    )
    # The simulation's particles (import.py --particles): the point cloud, its attributes and whether it
    # renders.
    particles = bpy.data.objects.get("particles")
    entry["particles"] = [
        {
            "points": len(inst.object.data.points),
            "radius": radii(inst.object.data),
            "attributes": sorted(a.name for a in inst.object.data.attributes),
            "guide_weight": (
                [float(v.value) for v in inst.object.data.attributes["guide_weight"].data]
                if "guide_weight" in inst.object.data.attributes else None
            ),
            "hide_render": particles.hide_render,
        }
        for inst in depsgraph.object_instances
        if particles and inst.object.name == "particles" and inst.object.type == "POINTCLOUD"
    ]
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
        v = vol.evaluated_get(depsgraph).data
        v.grids.load()
        entry["volume"] = {
            "file": bpy.path.abspath(v.grids.frame_filepath),
            "grids": sorted(g.name for g in v.grids),
            "is_sequence": vol.data.is_sequence,
        }
    info["frames"][str(f)] = entry
print("BLEND_INFO " + json.dumps(info))
