"""Builds a Blender scene from a hysph cache folder (docs/blender.md).

    blender -b --factory-startup --python pipeline/blender/import.py -- \
        --cache OUT/<scene> --blend OUT/<scene>/blend/scene.blend [--frames A-B] [--samples N] [--no-whitewater]

The scene: the water surface (surface/surface_NNNN.ply) as one object `water` whose mesh is loaded from the
cache for the current frame by a frame-change handler kept in the .blend as the text block `hysph_water.py`
(the .blend stays small; render.py runs it, the Blender UI runs it once scripts are trusted), or with
`--water embed` every mesh stored in the .blend, one object per frame shown on its own frame by keyed
visibility (no Python needed, but the file is ~10× the meshes' size: 3.5 GB for the 12K dam break); the VDB
sequence (vdb/fluid_NNNN.vdb) as one Volume object rendering its `density` grid; the far-field ocean
(ocean/ocean_NNNN.ply, when the scene has an [ocean]) as one object `ocean` streamed by the same handler,
with the same water material, whitened by its `foam` attribute (the foam shader `hysph_foam`) and faded over
the relaxation band by `blend`; the whitewater (whitewater/whitewater_NNNN.ply, when the scene has a
[whitewater]; left out with `--no-whitewater`) as one object `whitewater` streamed by the same handler, its
points turned into spheres of half the particle radius by a Geometry Nodes modifier, spray and foam with the
material `whitewater_foam`, bubbles with the dimmer `whitewater_bubbles`; floor, obstacles and static
boundaries from the container, the [[obstacle]] boxes, the [[boundaries]] meshes (placed as hysph places
them) and the [[hemisphere]] domes; a camera from [camera] (or hysph's default framing of the container);
a sun and a world colour; Cycles on the CPU. hysph's y-up coordinates are kept: everything hangs under one
empty, `hysph_root`, turned +90° about x so that y points up in Blender's z-up world.
"""

import argparse
import json
import math
import os
import re
import sys

import bpy
import numpy as np
from mathutils import Euler, Matrix, Quaternion, Vector

WATER_COLOUR = (0.8, 0.92, 1.0, 1.0)
FOAM_COLOUR = (0.95, 0.97, 1.0, 1.0)  # aerated water: nearly white (the speed foam, whitecaps, whitewater)
FOAM_SPEED = (1.5, 4.0)  # m/s: clear below, fully foamy above (the water material's `speed` ramp)
FOAM_MIX = 0.35  # how much of the transmission foam takes away at most
FOAM_ROUGHNESS = 0.35
WHITECAP_ROUGHNESS = 0.6  # the foam shader `hysph_foam` (whitecaps and whitewater): white and rough ...
FOAM_TRANSLUCENCY = 0.25  # ... and slightly translucent: this much of it is a Translucent BSDF
BUBBLE_DIM = 0.35  # bubbles (inside the water): FOAM_COLOUR times this, half transmissive
WHITEWATER_RADIUS = 0.5  # a diffuse particle's sphere radius, in particle radii
WORLD_COLOUR = (0.55, 0.62, 0.7)
DEFAULT_FOV = 40.0  # degrees, as hysph::preview::camera::DEFAULT_FOV


def parse_args(argv):
    p = argparse.ArgumentParser(prog="import.py", description=__doc__.split("\n")[0])
    p.add_argument("--cache", required=True, help="OUT/<scene>, the folder with scene.resolved.toml")
    p.add_argument("--blend", required=True, help="the .blend to write")
    p.add_argument("--frames", help="A-B: only these frames (default: every cached frame)")
    p.add_argument("--samples", type=int, default=32, help="Cycles samples (default 32)")
    p.add_argument(
        "--water", choices=("stream", "embed"), default="stream",
        help="stream: load each frame's mesh from the cache at frame change (default); embed: store every mesh",
    )
    p.add_argument("--resolution", type=int, nargs=2, default=(1280, 720), metavar=("W", "H"))
    p.add_argument(
        "--no-whitewater", action="store_true",
        help="leave the whitewater (whitewater/whitewater_NNNN.ply) out of the scene",
    )
    p.add_argument(
        "--volume-density",
        type=float,
        default=1.0,
        help="extinction per metre of the fluid volume inside the water (the export's `density` grid is the "
        "water volume fraction, 1 inside); default 1.0",
    )
    return p.parse_args(argv)


# ---------------------------------------------------------------------------------------------- cache files


def read_toml(path):
    """The resolved scene as a dict: tomllib where Blender's Python has it (3.11+), else a small parser."""
    with open(path, "rb") as f:
        data = f.read()
    try:
        import tomllib

        return tomllib.loads(data.decode())
    except ImportError:
        return parse_simple_toml(data.decode())


def parse_simple_toml(text):
    """Enough TOML for scene.resolved.toml: [table], [[array of tables]], whole-line comments, key = number,
    string, bool or a flat array of those."""
    root = table = {}
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("[["):
            table = {}
            root.setdefault(line.strip("[] "), []).append(table)
        elif line.startswith("["):
            table = root.setdefault(line.strip("[] "), {})
        else:
            key, value = (s.strip() for s in line.split("=", 1))
            table[key.strip('"')] = parse_simple_value(value)
    return root


def parse_simple_value(v):
    if v.startswith("["):
        return [parse_simple_value(x.strip()) for x in v.strip("[]").split(",") if x.strip()]
    if v.startswith('"'):
        return v.strip('"')
    if v in ("true", "false"):
        return v == "true"
    return float(v) if any(c in v for c in ".eEn") else int(v)


PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "<i2", "int16": "<i2", "ushort": "<u2", "uint16": "<u2",
    "int": "<i4", "int32": "<i4", "uint": "<u4", "uint32": "<u4",
    "float": "<f4", "float32": "<f4", "double": "<f8", "float64": "<f8",
}


def read_ply(path):
    """A binary little-endian PLY mesh: (vertices (N, 3), normals (N, 3) or None, triangles (M, 3), point
    attributes {name: (N, 3) or (N,)}: `velocity` from vx vy vz and `speed` when the file has them). Our own
    reader rather than Blender's importer, whose operator and options differ between versions and which
    (3.4) drops properties it does not know."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.find(b"end_header\n")
    if not data.startswith(b"ply\n") or end < 0:
        raise ValueError(f"{path}: not a PLY file")
    elements = []  # (name, count, [(property, numpy type)] or (list count type, list item type))
    for line in data[:end].decode("ascii").splitlines()[1:]:
        w = line.split()
        if w[0] == "format" and w[1] != "binary_little_endian":
            raise ValueError(f"{path}: format {w[1]}, expected binary_little_endian")
        if w[0] == "element":
            elements.append((w[1], int(w[2]), []))
        elif w[0] == "property" and w[1] == "list":
            elements[-1][2].append((w[4], (PLY_TYPES[w[2]], PLY_TYPES[w[3]])))
        elif w[0] == "property":
            elements[-1][2].append((w[2], PLY_TYPES[w[1]]))
    offset = end + len(b"end_header\n")
    verts, faces = None, np.zeros((0, 3), np.int64)
    for name, count, props in elements:
        if all(isinstance(t, str) for _, t in props):
            dtype = np.dtype(props)
            table = np.frombuffer(data, dtype, count, offset)
            offset += dtype.itemsize * count
            if name == "vertex":
                verts = table
        elif name == "face" and len(props) == 1:
            count_type, item_type = props[0][1]
            # Triangles only (our meshes): fixed-size records, checked.
            dtype = np.dtype([("n", count_type), ("v", item_type, 3)])
            table = np.frombuffer(data, dtype, count, offset)
            if count and not (table["n"] == 3).all():
                raise ValueError(f"{path}: faces that are not triangles")
            faces = table["v"].astype(np.int64)
            offset += dtype.itemsize * count
        else:
            raise ValueError(f"{path}: unsupported element {name}")
    if verts is None:
        raise ValueError(f"{path}: no vertex element")
    pos = np.stack([verts[c] for c in "xyz"], axis=1).astype(np.float32)
    has_normals = all(c in verts.dtype.names for c in ("nx", "ny", "nz"))
    nrm = np.stack([verts[c] for c in ("nx", "ny", "nz")], axis=1).astype(np.float32) if has_normals else None
    attrs = {}
    if all(c in verts.dtype.names for c in ("vx", "vy", "vz")):
        attrs["velocity"] = np.stack([verts[c] for c in ("vx", "vy", "vz")], axis=1).astype(np.float32)
    if "speed" in verts.dtype.names:
        attrs["speed"] = np.ascontiguousarray(verts["speed"], np.float32)
    # The far-field ocean's foam mask and blend (0 at the tank's inner region, 1 at its walls and beyond);
    # `fade` = 1 − blend is what the water material reads, so meshes without it (the near field) read 0.
    for name in ("foam", "blend"):
        if name in verts.dtype.names:
            attrs[name] = np.ascontiguousarray(verts[name], np.float32)
    # The whitewater's diffuse particles: `type` (0 spray, 1 foam, 2 bubble; INT), `age` and `life` (s).
    if "type" in verts.dtype.names:
        attrs["type"] = np.ascontiguousarray(verts["type"], np.int32)
    for name in ("age", "life"):
        if name in verts.dtype.names:
            attrs[name] = np.ascontiguousarray(verts[name], np.float32)
    if "blend" in attrs:
        attrs["fade"] = 1.0 - attrs["blend"]
    return pos, nrm, faces, attrs


def numbered_files(folder, prefix, ext):
    """{frame: path} for folder/prefix_NNNN.ext."""
    pattern = re.compile(rf"{prefix}_(\d+)\.{ext}$")
    found = {}
    if os.path.isdir(folder):
        for name in os.listdir(folder):
            m = pattern.match(name)
            if m:
                found[int(m.group(1))] = os.path.join(folder, name)
    return found


def frame_range(text, available):
    if text:
        a, _, b = text.partition("-")
        first, last = int(a), int(b or a)
    else:
        first, last = min(available), max(available)
    if first > last:
        raise ValueError(f"--frames {text}: empty range")
    return first, last


# --------------------------------------------------------------------------------------------- scene parts


def clear_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for coll in (bpy.data.meshes, bpy.data.materials, bpy.data.cameras, bpy.data.lights, bpy.data.collections):
        for block in list(coll):
            coll.remove(block)


def new_object(name, data, collection, parent):
    obj = bpy.data.objects.new(name, data)
    collection.objects.link(obj)
    obj.parent = parent
    return obj


def new_collection(scene, name):
    coll = bpy.data.collections.new(name)
    scene.collection.children.link(coll)
    return coll


def set_input(node, names, value):
    """Sets the first input of `node` named one of `names` (socket names differ between versions)."""
    for name in names:
        if name in node.inputs:
            node.inputs[name].default_value = value
            return True
    return False


def new_group(name, kind, inputs, outputs):
    """A node group with sockets [(socket type, name)] (the 3.x `inputs`/`outputs` or the 4.x `interface`)."""
    group = bpy.data.node_groups.new(name, kind)
    for in_out, sockets in (("INPUT", inputs), ("OUTPUT", outputs)):
        for socket_type, socket in sockets:
            if hasattr(group, "interface"):
                group.interface.new_socket(name=socket, in_out=in_out, socket_type=socket_type)
            else:
                (group.inputs if in_out == "INPUT" else group.outputs).new(socket_type, socket)
    return group


def foam_shader():
    """The shader node group `hysph_foam`, the one foam look of the ocean's whitecaps and the whitewater's
    spray and foam: a white (FOAM_COLOUR), rough (WHITECAP_ROUGHNESS) Principled BSDF mixed with
    FOAM_TRANSLUCENCY of a Translucent BSDF of the same colour (slightly translucent, as foam is)."""
    group = bpy.data.node_groups.get("hysph_foam")
    if group is not None:
        return group
    group = new_group("hysph_foam", "ShaderNodeTree", [], [("NodeSocketShader", "Shader")])
    nodes, links = group.nodes, group.links
    bsdf = nodes.new("ShaderNodeBsdfPrincipled")
    set_input(bsdf, ["Base Color"], FOAM_COLOUR)
    set_input(bsdf, ["Roughness"], WHITECAP_ROUGHNESS)
    translucent = nodes.new("ShaderNodeBsdfTranslucent")
    translucent.inputs["Color"].default_value = FOAM_COLOUR
    mix = nodes.new("ShaderNodeMixShader")
    mix.inputs["Fac"].default_value = FOAM_TRANSLUCENCY
    links.new(bsdf.outputs["BSDF"], mix.inputs[1])
    links.new(translucent.outputs["BSDF"], mix.inputs[2])
    links.new(mix.outputs["Shader"], nodes.new("NodeGroupOutput").inputs["Shader"])
    return group


def whitewater_materials():
    """`whitewater_foam` (spray and foam: the foam shader `hysph_foam`) and `whitewater_bubbles` (bubbles,
    which sit inside the water: FOAM_COLOUR × BUBBLE_DIM, half transmissive, IOR 1.0 so that they read as air
    pockets in the water rather than as glass)."""
    foam = bpy.data.materials.new("whitewater_foam")
    foam.use_nodes = True
    nodes = foam.node_tree.nodes
    nodes.remove(next(n for n in nodes if n.type == "BSDF_PRINCIPLED"))
    group = nodes.new("ShaderNodeGroup")
    group.name, group.node_tree = "foam", foam_shader()
    output = next(n for n in nodes if n.type == "OUTPUT_MATERIAL")
    foam.node_tree.links.new(group.outputs["Shader"], output.inputs["Surface"])
    bubbles = bpy.data.materials.new("whitewater_bubbles")
    bubbles.use_nodes = True
    bsdf = next(n for n in bubbles.node_tree.nodes if n.type == "BSDF_PRINCIPLED")
    set_input(bsdf, ["Base Color"], tuple(c * BUBBLE_DIM for c in FOAM_COLOUR[:3]) + (1.0,))
    set_input(bsdf, ["Roughness"], 0.3)
    set_input(bsdf, ["Transmission Weight", "Transmission"], 0.5)
    set_input(bsdf, ["IOR"], 1.0)
    return foam, bubbles


def whitewater_nodes(radius, foam, bubbles):
    """The Geometry Nodes group `hysph_whitewater`: the mesh's vertices become a point cloud of spheres of
    `radius` (Mesh to Points; Cycles renders points as spheres), split by the `type` attribute into spray and
    foam (type < 2, material `foam`) and bubbles (type 2, material `bubbles`), each point cloud an instance."""
    group = new_group(
        "hysph_whitewater", "GeometryNodeTree",
        [("NodeSocketGeometry", "Geometry")], [("NodeSocketGeometry", "Geometry")],
    )
    nodes, links = group.nodes, group.links
    points = nodes.new("GeometryNodeMeshToPoints")
    points.name = "points"
    points.inputs["Radius"].default_value = radius
    links.new(nodes.new("NodeGroupInput").outputs[0], points.inputs["Mesh"])
    kind = nodes.new("GeometryNodeInputNamedAttribute")
    kind.data_type = "FLOAT"
    kind.inputs["Name"].default_value = "type"
    is_bubble = nodes.new("FunctionNodeCompare")
    is_bubble.data_type, is_bubble.operation = "FLOAT", "GREATER_THAN"
    # The enabled output: 3.x has one socket "Attribute" per data type.
    links.new(next(o for o in kind.outputs if o.name == "Attribute" and o.enabled), is_bubble.inputs[0])
    is_bubble.inputs[1].default_value = 1.5  # type 2
    split = nodes.new("GeometryNodeSeparateGeometry")
    split.domain = "POINT"
    links.new(points.outputs["Points"], split.inputs["Geometry"])
    links.new(is_bubble.outputs["Result"], split.inputs["Selection"])
    # Two instances rather than Join Geometry, which keeps one material per point cloud (Blender 3.4).
    join = nodes.new("GeometryNodeGeometryToInstance")
    for output, material in (("Inverted", foam), ("Selection", bubbles)):
        setter = nodes.new("GeometryNodeSetMaterial")
        setter.name = material.name
        setter.inputs["Material"].default_value = material
        links.new(split.outputs[output], setter.inputs["Geometry"])
        links.new(setter.outputs["Geometry"], join.inputs["Geometry"])
    links.new(join.outputs["Instances"], nodes.new("NodeGroupOutput").inputs[0])
    return group


def water_material():
    """Clear water (Principled BSDF: transmission 1, IOR 1.33, roughness 0.02, slightly blue) that turns
    whiter and rougher where the surface moves fast: the mesh's `speed` attribute, mapped from
    FOAM_SPEED[0]..[1] m/s to 0..1 (clamped), mixes in FOAM_COLOUR, lowers the transmission by up to
    FOAM_MIX and raises the roughness to FOAM_ROUGHNESS, as aerated water in splashes and jets is. A mesh
    without `speed` reads 0 there and stays clear. The far-field ocean shares it: its `foam` attribute (the
    Jacobian's whitecaps) mixes the water towards the foam shader `hysph_foam` (node `whitecaps`), and its
    `fade` (1 − blend) towards a transparent one (node `skirt`), so the ocean's skirt over the relaxation band
    fades into the near-field surface; the near-field mesh has neither attribute and reads 0 for both."""
    mat = bpy.data.materials.new("water")
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    bsdf = next(n for n in nodes if n.type == "BSDF_PRINCIPLED")
    set_input(bsdf, ["Base Color"], WATER_COLOUR)
    set_input(bsdf, ["Transmission Weight", "Transmission"], 1.0)  # 4.x, 3.x
    set_input(bsdf, ["IOR"], 1.33)
    set_input(bsdf, ["Roughness"], 0.02)
    speed = nodes.new("ShaderNodeAttribute")
    speed.name = speed.attribute_name = "speed"
    ramp = nodes.new("ShaderNodeMapRange")  # clamps by default
    ramp.name = "foam"
    ramp.inputs["From Min"].default_value, ramp.inputs["From Max"].default_value = FOAM_SPEED
    links.new(speed.outputs["Fac"], ramp.inputs["Value"])
    foam = ramp.outputs["Result"]
    colour = nodes.new("ShaderNodeMixRGB")
    colour.inputs["Color1"].default_value = WATER_COLOUR
    colour.inputs["Color2"].default_value = FOAM_COLOUR
    links.new(foam, colour.inputs["Fac"])
    links.new(colour.outputs["Color"], bsdf.inputs["Base Color"])
    for socket, clear, foamy in (
        (next(n for n in ("Transmission Weight", "Transmission") if n in bsdf.inputs), 1.0, 1.0 - FOAM_MIX),
        ("Roughness", 0.02, FOAM_ROUGHNESS),
    ):
        blend = nodes.new("ShaderNodeMapRange")
        blend.inputs["To Min"].default_value, blend.inputs["To Max"].default_value = clear, foamy
        links.new(foam, blend.inputs["Value"])
        links.new(blend.outputs["Result"], bsdf.inputs[socket])
    output = next(n for n in nodes if n.type == "OUTPUT_MATERIAL")
    white = nodes.new("ShaderNodeGroup")
    white.name, white.node_tree = "whitecap", foam_shader()
    shader = bsdf.outputs["BSDF"]
    for name, attribute, other in (("whitecaps", "foam", white.outputs["Shader"]), ("skirt", "fade", None)):
        attr = nodes.new("ShaderNodeAttribute")
        attr.name, attr.attribute_name = f"{name}_{attribute}", attribute
        mix = nodes.new("ShaderNodeMixShader")
        mix.name = name
        if other is None:
            other = nodes.new("ShaderNodeBsdfTransparent").outputs["BSDF"]
        links.new(attr.outputs["Fac"], mix.inputs["Fac"])
        links.new(shader, mix.inputs[1])
        links.new(other, mix.inputs[2])
        shader = mix.outputs["Shader"]
    links.new(shader, output.inputs["Surface"])
    return mat


def diffuse_material(name, colour, checker=None):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes = mat.node_tree.nodes
    bsdf = next(n for n in nodes if n.type == "BSDF_PRINCIPLED")
    set_input(bsdf, ["Base Color"], colour)
    set_input(bsdf, ["Roughness"], 0.8)
    if checker:
        tex = nodes.new("ShaderNodeTexChecker")
        tex.inputs["Color1"].default_value = colour
        tex.inputs["Color2"].default_value = checker
        tex.inputs["Scale"].default_value = 8.0
        mat.node_tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def mesh_from_ply(name, path, material):
    """A mesh from a PLY file (without faces: vertices only), with its normals as custom normals and its
    velocity (FLOAT_VECTOR, m/s in the file's coordinates: Cycles' motion blur reads a point attribute named
    `velocity`), speed, foam, blend, fade, age, life (FLOAT) and type (INT) as point attributes."""
    pos, nrm, tris, attrs = read_ply(path)
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(pos))
    mesh.vertices.foreach_set("co", pos.ravel())
    mesh.loops.add(tris.size)
    mesh.loops.foreach_set("vertex_index", tris.ravel())
    mesh.polygons.add(len(tris))
    mesh.polygons.foreach_set("loop_start", np.arange(0, tris.size, 3))
    if not bpy.types.MeshPolygon.bl_rna.properties["loop_total"].is_readonly:  # 3.x; 4.x derives it
        mesh.polygons.foreach_set("loop_total", np.full(len(tris), 3))
    mesh.polygons.foreach_set("use_smooth", np.ones(len(tris), bool))
    mesh.update(calc_edges=True)
    if nrm is not None and len(pos):
        if hasattr(mesh, "use_auto_smooth"):  # before 4.1, custom normals need auto smooth
            mesh.use_auto_smooth = True
        mesh.normals_split_custom_set_from_vertices(nrm)
    for attr, values in attrs.items():
        vector = values.ndim == 2
        kind = "FLOAT_VECTOR" if vector else "INT" if values.dtype.kind == "i" else "FLOAT"
        a = mesh.attributes.new(attr, kind, "POINT")
        a.data.foreach_set("vector" if vector else "value", values.ravel())
    if material is not None:
        mesh.materials.append(material)
    return mesh


WATER_HANDLER = '''# Written by hysph's pipeline/blender/import.py: loads the water surface, the far-field ocean and the
# whitewater of the current frame from the cache (objects "water", "ocean" and "whitewater", custom properties hysph_surfaces (the folder),
# hysph_prefix (the file name's), hysph_first, hysph_last). Registered when the .blend is opened with
# trusted scripts, or when pipeline/blender/render.py runs it.
import math
import os

import bpy
import numpy as np
from bpy.app.handlers import persistent

PLY_TYPES = %(types)r

%(read_ply)s

%(mesh_from_ply)s

def hysph_stream(obj, scene):
    if obj is None or "hysph_surfaces" not in obj:
        return
    # The nearest frame: motion blur evaluates subframes around F (F − 1 + 0.75 …), which keep F's mesh.
    frame = min(max(int(math.floor(scene.frame_current_final + 0.5)), obj["hysph_first"]), obj["hysph_last"])
    name = f"{obj.get('hysph_prefix', 'surface')}_{frame:04d}"
    if obj.data.name == name:
        return
    old = obj.data
    path = os.path.join(bpy.path.abspath(obj["hysph_surfaces"]), name + ".ply")
    obj.data = mesh_from_ply(name, path, old.materials[0] if old.materials else None)
    if old.users == 0:
        bpy.data.meshes.remove(old)


@persistent
def hysph_water(scene, *_):
    for name in ("water", "ocean", "whitewater"):
        hysph_stream(bpy.data.objects.get(name), scene)


for h in [h for h in bpy.app.handlers.frame_change_pre if getattr(h, "__name__", "") == "hysph_water"]:
    bpy.app.handlers.frame_change_pre.remove(h)
bpy.app.handlers.frame_change_pre.append(hysph_water)
hysph_water(bpy.context.scene)
'''


def streamed_object(scene, root, name, prefix, files, first, last, blend, material):
    """One object `name` in a collection of that name showing files[first]; the handler swaps in each
    frame's mesh prefix_NNNN.ply from the files' folder."""
    coll = new_collection(scene, name)
    obj = new_object(name, mesh_from_ply(f"{prefix}_{first:04d}", files[first], material), coll, root)
    folder = os.path.dirname(files[first])
    obj["hysph_surfaces"] = bpy.path.relpath(folder, start=os.path.dirname(blend))
    obj["hysph_prefix"] = prefix
    obj["hysph_first"], obj["hysph_last"] = first, last
    return folder


def add_handler(scene):
    """The text block `hysph_water.py` that streams the `water`, `ocean` and `whitewater` meshes, run once
    here."""
    import inspect

    text = bpy.data.texts.new("hysph_water.py")
    text.from_string(WATER_HANDLER % {
        "types": PLY_TYPES,
        "read_ply": inspect.getsource(read_ply),
        "mesh_from_ply": inspect.getsource(mesh_from_ply),
    })
    text.use_module = True  # runs on open when the user trusts the file's scripts
    scene.render.use_lock_interface = True  # the handler changes data while Cycles renders
    exec(compile(text.as_string(), text.name, "exec"), {"__name__": "hysph_water"})


def add_streamed_water(scene, root, surfaces, first, last, blend, material):
    """One object `water`; the handler text block swaps in each frame's mesh from the cache."""
    folder = streamed_object(scene, root, "water", "surface", surfaces, first, last, blend, material)
    print(f"import.py: water: {last - first + 1} surface meshes streamed from {folder}, frames {first}-{last}")


def add_ocean(scene, root, oceans, first, last, blend, material):
    """The far-field ocean: one object `ocean` streamed like the water, with the same material."""
    missing = [f for f in range(first, last + 1) if f not in oceans]
    if missing:
        raise ValueError(f"ocean: frames {missing} missing for the range {first}-{last} (run `hysph ocean`)")
    folder = streamed_object(scene, root, "ocean", "ocean", oceans, first, last, blend, material)
    print(f"import.py: ocean: {last - first + 1} far-field meshes streamed from {folder}, frames {first}-{last}")


def add_whitewater(scene, root, files, first, last, blend, radius):
    """The whitewater: one object `whitewater` streamed like the water (whitewater_NNNN.ply: the diffuse
    particles as vertices with their `type`, `velocity`, `age` and `life`), turned into spheres of `radius`
    by the Geometry Nodes modifier `whitewater` (whitewater_nodes)."""
    missing = [f for f in range(first, last + 1) if f not in files]
    if missing:
        raise ValueError(
            f"whitewater: frames {missing} missing for the range {first}-{last} (run `hysph whitewater`)"
        )
    folder = streamed_object(scene, root, "whitewater", "whitewater", files, first, last, blend, None)
    modifier = bpy.data.objects["whitewater"].modifiers.new("whitewater", "NODES")
    modifier.node_group = whitewater_nodes(radius, *whitewater_materials())
    print(
        f"import.py: whitewater: {last - first + 1} diffuse particle files streamed from {folder}, frames "
        f"{first}-{last}, spheres of radius {radius:.4g} m"
    )


def add_water(scene, root, surfaces, first, last, mat, name="water", prefix="surface"):
    """One object per frame, shown only on its frame: visibility keyed at F−1 (hidden), F (shown) and F+1
    (hidden). Boolean properties animate in steps, so no frame shows two meshes or none. The first and last
    meshes stay shown before and after the range. (The ocean too, with name "ocean", prefix "ocean".)"""
    coll = new_collection(scene, name)
    for frame in range(first, last + 1):
        obj = new_object(f"{name}_{frame:04d}", mesh_from_ply(f"{prefix}_{frame:04d}", surfaces[frame], mat), coll, root)
        for f, hidden in ((frame - 1, True), (frame, False), (frame + 1, True)):
            if (f < first and hidden) or (f > last and hidden):
                continue
            obj.hide_render = obj.hide_viewport = hidden
            obj.keyframe_insert("hide_render", frame=f)
            obj.keyframe_insert("hide_viewport", frame=f)
    print(f"import.py: {name}: {last - first + 1} {prefix} meshes, frames {first}-{last}")


def add_volume(scene, root, vdbs, cache, blend, density_scale):
    if not vdbs:
        print(f"import.py: no VDB volumes in {os.path.join(cache, 'vdb')}: the scene has no fluid volume")
        return
    first_file = vdbs[min(vdbs)]
    vol = bpy.data.volumes.new("fluid")
    # Relative to the .blend ("//"), so the cache folder can move as a whole.
    vol.filepath = "//" + os.path.relpath(first_file, os.path.dirname(os.path.abspath(blend))).replace(os.sep, "/")
    vol.is_sequence = True
    vol.frame_start = min(vdbs)  # the scene frame that shows file number min(vdbs) ...
    vol.frame_offset = min(vdbs) - 1  # ... whatever number the first file has
    vol.frame_duration = max(vdbs) - min(vdbs) + 1
    vol.sequence_mode = "CLIP"
    obj = new_object("fluid_volume", vol, new_collection(scene, "volume"), root)
    # The grids of the first file, as the evaluated volume on that frame sees them.
    scene.frame_set(min(vdbs))
    grids = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data.grids
    grids.load()
    names = [g.name for g in grids]
    if "density" not in names:
        raise ValueError(f"{first_file}: no `density` grid (grids: {names}; {grids.error_message})")
    if "velocity" in names:
        vol.velocity_grid = "velocity"  # motion blur
    mat = bpy.data.materials.new("fluid_volume")
    mat.use_nodes = True
    nodes = mat.node_tree.nodes
    nodes.remove(next(n for n in nodes if n.type == "BSDF_PRINCIPLED"))
    pv = nodes.new("ShaderNodeVolumePrincipled")
    set_input(pv, ["Color"], (0.75, 0.88, 1.0, 1.0))
    set_input(pv, ["Density"], density_scale)
    set_input(pv, ["Density Attribute"], "density")
    output = next(n for n in nodes if n.type == "OUTPUT_MATERIAL")
    mat.node_tree.links.new(pv.outputs["Volume"], output.inputs["Volume"])
    vol.materials.append(mat)
    print(f"import.py: volume: {len(vdbs)} VDB files, grids {names}")


def read_obj(path):
    """Vertices and faces (0-based) of an OBJ file's `v` and `f` lines (`f a/b/c …` and negative indices too)."""
    verts, faces = [], []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                verts.append(tuple(float(x) for x in parts[1:4]))
            elif parts[0] == "f":
                idx = [int(p.split("/")[0]) for p in parts[1:]]
                faces.append(tuple(i - 1 if i > 0 else len(verts) + i for i in idx))
    return verts, faces


def placed(verts, boundary):
    """A `[[boundaries]]` mesh's vertices placed as hysph places them: x ↦ R(scale ⊙ x) + translate, R the
    rotation `rotate` (degrees about x, then y, then z; src/scene/bodies.rs `rotation`)."""
    scale = boundary.get("scale", 1.0)
    s = Vector(scale if isinstance(scale, list) else (scale, scale, scale))
    r = Euler([math.radians(a) for a in boundary.get("rotate", (0.0, 0.0, 0.0))], "XYZ").to_matrix()
    t = Vector(boundary.get("translate", (0.0, 0.0, 0.0)))
    return [tuple(r @ Vector((v[0] * s.x, v[1] * s.y, v[2] * s.z)) + t) for v in verts]


def dome(centre, radius, rings=24, segments=64):
    """The upper half of a sphere (y up, flat side at the centre's height): a `[[hemisphere]]` boundary."""
    c = Vector(centre)
    verts = [tuple(c + Vector((0.0, radius, 0.0)))]
    for i in range(1, rings + 1):
        polar = 0.5 * math.pi * i / rings
        for j in range(segments):
            az = 2.0 * math.pi * j / segments
            verts.append(tuple(c + radius * Vector((math.sin(polar) * math.cos(az), math.cos(polar),
                                                     -math.sin(polar) * math.sin(az)))))
    faces = [(0, 1 + j, 1 + (j + 1) % segments) for j in range(segments)]
    for i in range(rings - 1):
        a, b = 1 + i * segments, 1 + (i + 1) * segments
        faces += [(a + j, b + j, b + (j + 1) % segments, a + (j + 1) % segments) for j in range(segments)]
    return verts, faces


def add_set(scene, root, resolved):
    """The floor under the container, the obstacle boxes, the `[[boundaries]]` meshes and the
    `[[hemisphere]]` domes (static)."""
    coll = new_collection(scene, "set")
    lo, hi = Vector(resolved["container"]["min"]), Vector(resolved["container"]["max"])
    size = hi - lo
    floor = bpy.data.meshes.new("floor")
    pad = 2.0 * max(size.x, size.z)
    x0, x1, z0, z1 = lo.x - pad, hi.x + pad, lo.z - pad, hi.z + pad
    floor.from_pydata([(x0, lo.y, z0), (x0, lo.y, z1), (x1, lo.y, z1), (x1, lo.y, z0)], [], [(0, 1, 2, 3)])
    floor.materials.append(diffuse_material("floor", (0.6, 0.6, 0.6, 1.0), checker=(0.35, 0.35, 0.38, 1.0)))
    new_object("floor", floor, coll, root)
    grey = diffuse_material("obstacle", (0.7, 0.45, 0.3, 1.0))
    for i, box in enumerate(resolved.get("obstacle", [])):
        if "min" not in box or "max" not in box:
            print(f"import.py: obstacle {i} is not a box; left out")
            continue
        a, b = box["min"], box["max"]
        corners = [(x, y, z) for x in (a[0], b[0]) for y in (a[1], b[1]) for z in (a[2], b[2])]
        quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
        mesh = bpy.data.meshes.new(f"obstacle_{i}")
        mesh.from_pydata(corners, [], quads)
        mesh.materials.append(grey)
        new_object(f"obstacle_{i}", mesh, coll, root)
    white = diffuse_material("boundary", (0.85, 0.83, 0.8, 1.0))
    for i, b in enumerate(resolved.get("boundaries", [])):
        verts, faces = read_obj(b["mesh"])
        mesh = bpy.data.meshes.new(f"boundary_{i}")
        mesh.from_pydata(placed(verts, b), [], faces)
        mesh.materials.append(white)
        new_object(f"boundary_{i}", mesh, coll, root)
    rock = diffuse_material("rock", (0.22, 0.2, 0.18, 1.0))
    for i, h in enumerate(resolved.get("hemisphere", [])):
        mesh = bpy.data.meshes.new(f"hemisphere_{i}")
        verts, faces = dome(h["center"], float(h["radius"]))
        mesh.from_pydata(verts, [], faces)
        mesh.materials.append(rock)
        new_object(f"hemisphere_{i}", mesh, coll, root)


def default_camera(lo, hi, aspect):
    """hysph's default view of a box (hysph::preview::Camera::framing): from the front (+z) and 25° above,
    just far enough that every corner is in view with a 5 % margin."""
    lo, hi = Vector(lo), Vector(hi)
    centre = (lo + hi) / 2
    e = math.radians(25.0)
    forward = -Vector((0.0, math.sin(e), math.cos(e)))
    right = forward.cross(Vector((0, 1, 0))).normalized()
    up = right.cross(forward)
    tan_y = math.tan(math.radians(DEFAULT_FOV) / 2)
    tan_x = tan_y * max(aspect, 1e-3)
    d = 1e-3
    for i in range(8):
        c = Vector((hi.x if i & 1 else lo.x, hi.y if i & 2 else lo.y, hi.z if i & 4 else lo.z)) - centre
        along = c.dot(forward)
        d = max(d, 1.05 * abs(c.dot(up)) / tan_y - along, 1.05 * abs(c.dot(right)) / tan_x - along)
    d = max(d, 1.01 * (hi - lo).length / 2 + 1e-3)
    return {"position": list(centre - d * forward), "target": list(centre), "up": [0, 1, 0], "fov": DEFAULT_FOV}


def add_camera(scene, root, resolved, aspect):
    cam = resolved.get("camera")
    if cam is None:
        cam = default_camera(resolved["container"]["min"], resolved["container"]["max"], aspect)
        print("import.py: no [camera] in the scene: hysph's default framing of the container")
    pos, target = Vector(cam["position"]), Vector(cam["target"])
    forward = (target - pos).normalized()
    right = forward.cross(Vector(cam.get("up", [0, 1, 0]))).normalized()
    up = right.cross(forward)
    data = bpy.data.cameras.new("camera")
    data.sensor_fit = "VERTICAL"
    data.angle_y = math.radians(cam.get("fov", DEFAULT_FOV))
    data.clip_start, data.clip_end = 0.01, 1000.0
    obj = new_object("camera", data, scene.collection, root)
    # Blender cameras look along local −z with local +y up.
    m = Matrix((right, up, -forward)).transposed().to_4x4()
    m.translation = pos
    obj.matrix_basis = m
    scene.camera = obj


def add_light_and_world(scene, root):
    sun = bpy.data.lights.new("sun", "SUN")
    sun.energy = 3.0
    sun.angle = math.radians(3.0)
    obj = new_object("sun", sun, scene.collection, root)
    towards_sun = Vector((0.4, 1.0, 0.6)).normalized()  # y up: high, to the right and in front
    obj.rotation_mode = "QUATERNION"
    obj.rotation_quaternion = towards_sun.to_track_quat("Z", "Y")  # a sun shines along its local −z
    world = scene.world or bpy.data.worlds.new("world")
    scene.world = world
    world.use_nodes = True
    bg = next(n for n in world.node_tree.nodes if n.type == "BACKGROUND")
    bg.inputs["Color"].default_value = (*WORLD_COLOUR, 1.0)
    bg.inputs["Strength"].default_value = 1.0


def setup_render(scene, resolved, first, last, args):
    fps = float(resolved["simulation"]["fps"])
    scene.render.fps = max(1, round(fps))
    scene.render.fps_base = scene.render.fps / fps
    scene.frame_start, scene.frame_end = first, last
    scene.frame_set(first)
    scene.render.resolution_x, scene.render.resolution_y = args.resolution
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGB"
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = args.samples
    scene.cycles.preview_samples = min(args.samples, 16)
    # Motion blur (shutter ½ frame): the water from its meshes' `velocity` attribute, the volume from its
    # velocity grid, the bodies from their keyframes.
    scene.render.use_motion_blur = True
    disable_denoising_without_oidn(scene)


def disable_denoising_without_oidn(scene):
    """Cycles fails to render when denoising is on in a build without OpenImageDenoise (Debian's 3.4)."""
    import _cycles

    if not getattr(_cycles, "with_openimagedenoise", False):
        scene.cycles.use_denoising = False
        scene.cycles.use_preview_denoising = False


def add_bodies(scene, root, cache):
    """Rigid bodies: each body's mesh (vdb/body_<name>_NNNN.ply of the first frame, brought back to the body
    frame) as an object whose location and rotation are keyframed on every frame from sim/bodies_NNNN.json."""
    poses = numbered_files(os.path.join(cache, "sim"), "bodies", "json")
    if not poses:
        return
    frames = sorted(poses)
    coll = new_collection(scene, "bodies")
    material = diffuse_material("body", (0.75, 0.2, 0.15, 1.0))
    with open(poses[frames[0]]) as f:
        first = json.load(f)["bodies"]
    for body in first:
        name = body["name"]
        ply = os.path.join(cache, "vdb", "body_%s_%04d.ply" % (name, frames[0]))
        if not os.path.exists(ply):
            print(f"import.py: {ply} missing (run the vdb stage); body {name} left out")
            continue
        mesh = mesh_from_ply(f"body_{name}", ply, material)
        # The exported mesh is in world coordinates; the object carries the pose instead.
        pose = Matrix.Translation(Vector(body["translation"])) @ Quaternion(wxyz(body["rotation"])).to_matrix().to_4x4()
        mesh.transform(pose.inverted())
        mesh.polygons.foreach_set("use_smooth", np.zeros(len(mesh.polygons), bool))
        obj = new_object(f"body_{name}", mesh, coll, root)
        obj.rotation_mode = "QUATERNION"
        for frame in frames:
            with open(poses[frame]) as f:
                state = next((b for b in json.load(f)["bodies"] if b["name"] == name), None)
            if state is None:
                continue
            obj.location = state["translation"]
            obj.rotation_quaternion = wxyz(state["rotation"])
            obj.keyframe_insert("location", frame=frame)
            obj.keyframe_insert("rotation_quaternion", frame=frame)
        print(f"import.py: body {name}: {len(frames)} keyframed poses")


def wxyz(q):
    """hysph's quaternion (x, y, z, w) in Blender's order (w, x, y, z)."""
    return (q[3], q[0], q[1], q[2])


# ----------------------------------------------------------------------------------------------------- main


def main(argv):
    args = parse_args(argv)
    cache, blend = os.path.abspath(args.cache), os.path.abspath(args.blend)
    resolved = read_toml(os.path.join(cache, "scene.resolved.toml"))
    surfaces = numbered_files(os.path.join(cache, "surface"), "surface", "ply")
    vdbs = numbered_files(os.path.join(cache, "vdb"), "fluid", "vdb")
    oceans = numbered_files(os.path.join(cache, "ocean"), "ocean", "ply")
    whitewater = numbered_files(os.path.join(cache, "whitewater"), "whitewater", "ply")
    if args.no_whitewater:
        whitewater = {}
    if not surfaces and not vdbs:
        raise ValueError(f"{cache}: no surface/surface_NNNN.ply and no vdb/fluid_NNNN.vdb")
    first, last = frame_range(args.frames, surfaces or vdbs)
    if surfaces:
        missing = [f for f in range(first, last + 1) if f not in surfaces]
        if missing:
            raise ValueError(f"{cache}/surface: frames {missing} missing for the range {first}-{last}")

    os.makedirs(os.path.dirname(blend), exist_ok=True)
    clear_scene()
    bpy.ops.wm.save_as_mainfile(filepath=blend)  # so that "//" paths resolve from here on
    scene = bpy.context.scene
    root = bpy.data.objects.new("hysph_root", None)
    scene.collection.objects.link(root)
    root.rotation_euler = (math.pi / 2, 0.0, 0.0)  # hysph y up → Blender z up: (x, y, z) ↦ (x, −z, y)

    material = water_material()  # one water material for the near-field surface and the far-field ocean
    if args.water == "stream":
        if surfaces:
            add_streamed_water(scene, root, surfaces, first, last, blend, material)
        if oceans:
            add_ocean(scene, root, oceans, first, last, blend, material)
    else:
        if surfaces:
            add_water(scene, root, surfaces, first, last, material)
        if oceans:
            add_water(scene, root, oceans, first, last, material, "ocean", "ocean")
    if whitewater:  # streamed in both modes: diffuse particles are small files, many per second of shot
        radius = WHITEWATER_RADIUS * float(resolved["simulation"]["particle_radius"])
        add_whitewater(scene, root, whitewater, first, last, blend, radius)
    if (args.water == "stream" and (surfaces or oceans)) or whitewater:
        add_handler(scene)
    # The export's `density` grid is the water volume fraction φ (1 inside, ½ at the surface), so
    # --volume-density is the volume's density inside the water.
    add_volume(scene, root, vdbs, cache, blend, args.volume_density)
    add_set(scene, root, resolved)
    add_bodies(scene, root, cache)
    add_camera(scene, root, resolved, args.resolution[0] / args.resolution[1])
    add_light_and_world(scene, root)
    setup_render(scene, resolved, first, last, args)
    bpy.ops.wm.save_mainfile()
    print(f"import.py: wrote {blend} (Blender {bpy.app.version_string}, frames {first}-{last})")


if __name__ == "__main__":
    try:
        main(sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else [])
    except Exception as e:  # Blender exits 0 after a failed script unless told otherwise
        import traceback

        traceback.print_exc()
        print(f"import.py: error: {e}", file=sys.stderr)
        sys.exit(1)
