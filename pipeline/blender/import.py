"""Builds a Blender scene from a hysph cache folder (docs/blender.md). Blender 4.5 as the Python module bpy
(pipeline/setup.sh installs it into target/blender-venv):

    target/blender-venv/bin/python pipeline/blender/import.py -- \
        --cache OUT/<scene> --blend OUT/<scene>/blend/scene.blend [--frames A-B] [--step S] [--samples N] \
        [--resolution W H] [--no-whitewater] [--water stream|embed] [--volume-density D] [--particles]

(`blender -b --factory-startup --python pipeline/blender/import.py -- …` runs it too, with a Blender 4.5.)
The .blend needs no script to play or render: the water surface (surface/surface_NNNN.ply), the whitewater
(whitewater/whitewater_NNNN.ply) and a PLY far field (ocean/ocean_NNNN.ply) are objects whose Geometry Nodes
import the file of the scene frame (Import PLY, paths relative to the .blend), with the PLY's vx vy vz as the
`velocity` attribute that Cycles motion-blurs along; with `--water embed` the surface meshes are stored in
the .blend instead, one object per frame shown on its own frame by keyed visibility. The whitewater is a
point cloud of spheres sized by type and age (spray and foam `whitewater_foam`, bubbles
`whitewater_bubbles`). When the cache has ocean/cascades.json, the far field is a disc of rings out to the
horizon displaced at render time by the EXR cascades (geometry nodes, image sequences). The VDB sequence
(vdb/fluid_NNNN.vdb) is one Volume object; rigid bodies are keyframed objects; the set (floor, obstacles,
[[boundaries]] meshes, [[hemisphere]] domes), a shot camera from [camera] (or hysph's default framing), a
Nishita sky with a sun lamp matched to it, and Cycles on the CPU with OpenImageDenoise and motion blur.
hysph's y-up coordinates are kept: everything hangs under one empty, `hysph_root`, turned +90° about x so
that (x, y, z) in the cache is (x, −z, y) in Blender.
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
WHITEWATER_RADIUS = 0.5  # a grown foam particle's sphere radius, in particle radii ...
WHITEWATER_SIZE = (0.7, 1.0, 0.6)  # ... times this by type (spray, foam, bubble) ...
WHITEWATER_GROW = 0.2  # ... and times ½ at age 0, growing linearly to 1 at this age (s)
ABSORPTION_COLOUR = (0.45, 0.8, 0.85, 1.0)  # the water's Volume Absorption: what 1/density m of water lets through
ABSORPTION_DENSITY = 1.5  # per metre: shallow water reads lighter than deep (a tank of clear water) ...
SEA_ABSORPTION_DENSITY = 10.0  # ... and with a far field: a model sea seen at full scale, whose floor fades out
DEEP_COLOUR = (0.008, 0.016, 0.022, 1.0)  # the far field's water body (`deep_water`): what deep water sends back
SUN_ELEVATION = 35.0  # degrees above the horizon, for the Nishita sky and the sun lamp alike
SUN_ROTATION = 140.0  # degrees: the sky's sun rotation about Blender's z (0: towards +y, 90: towards +x)
SUN_STRENGTH = 4.0  # the sun lamp's irradiance (W/m²); the sky's own sun disc is off
SKY_STRENGTH = 0.25  # the Nishita sky's background strength
SURFACE_FOAM_REACH = 3.0  # particle radii: the surface is foam this close to the whitewater's foam particles
SEAM_MARGIN = 3.0  # particle radii: the near-field surface's points this close to a banded wall are deleted
OCEAN_RADIUS = 5000.0  # m: the cascade far field's disc, out to the horizon
OCEAN_SEGMENTS = 256  # vertices per ring of that disc
DEFAULT_FOV = 40.0  # degrees, as hysph::preview::camera::DEFAULT_FOV


def parse_args(argv):
    p = argparse.ArgumentParser(prog="import.py", description=__doc__.split("\n")[0])
    p.add_argument("--cache", required=True, help="OUT/<scene>, the folder with scene.resolved.toml")
    p.add_argument("--blend", required=True, help="the .blend to write")
    p.add_argument("--frames", help="A-B: only these frames (default: every cached frame)")
    p.add_argument("--samples", type=int, default=32, help="Cycles samples (default 32)")
    p.add_argument(
        "--step", type=int, default=1,
        help="the scene's frame step: render every S-th frame (only those surface and whitewater files are needed)",
    )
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
        "--particles", action="store_true",
        help="also bring the simulation's particles (sim/frame_NNNN.ply) as a point cloud `particles` with every "
        "frame property (density, guide_weight, vorticity, omega_x …) as a point attribute; viewport only",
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


def water_surface(bsdf, deep):
    """A Principled BSDF as water's surface (IOR 1.33, roughness 0.02): clear (transmission 1, WATER_COLOUR)
    or, with `deep`, opaque deep water (DEEP_COLOUR)."""
    set_input(bsdf, ["Base Color"], DEEP_COLOUR if deep else WATER_COLOUR)
    set_input(bsdf, ["Transmission Weight", "Transmission"], 0.0 if deep else 1.0)  # 4.x, 3.x
    set_input(bsdf, ["IOR"], 1.33)
    set_input(bsdf, ["Roughness"], 0.02)


def water_material(deep=False, absorption_density=ABSORPTION_DENSITY):
    """Clear water (Principled BSDF: transmission 1, IOR 1.33, roughness 0.02, slightly blue) that turns
    whiter and rougher where the surface moves fast: the mesh's `speed` attribute, mapped from
    FOAM_SPEED[0]..[1] m/s to 0..1 (clamped), mixes in FOAM_COLOUR, lowers the transmission by up to
    FOAM_MIX and raises the roughness to FOAM_ROUGHNESS, as aerated water in splashes and jets is. A mesh
    without `speed` reads 0 there and stays clear. The far-field ocean shares it: its `foam` attribute (the
    Jacobian's whitecaps) mixes the water towards the foam shader `hysph_foam` (node `whitecaps`). A
    Volume Absorption (ABSORPTION_COLOUR, `absorption_density` per metre) fills the water's inside.

    With `deep`, the far field's `deep_water`: the same surface and whitecaps, but opaque. Its body is
    DEEP_COLOUR, what light that enters deep water sends back, in place of refraction into a volume with no
    floor: refracted rays under an open sheet only ever reach that colour (or the floor beyond the tank), and
    they were a third of a frame's render time (12.1 s against 8.3 s on the shot's frame 25).

    The seam (node `skirt`, by the mesh's `fade`, 0 where it has none): over the relaxation band the far
    field's skirt turns transparent towards the tank, while the near-field surface turns into the far
    field's opaque deep water (node `skirt_deep`) towards the walls. Wherever one surface lies over the
    other, what shows through the upper one's skirt is the lower one shaded alike, and no ray passes both:
    two complementary transparencies would let f(1 − f) of the rays through both, a dark band of the floor."""
    mat = bpy.data.materials.new("deep_water" if deep else "water")
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    bsdf = next(n for n in nodes if n.type == "BSDF_PRINCIPLED")
    water_surface(bsdf, deep)
    clear = 0.0 if deep else 1.0  # the clear water's transmission
    speed = nodes.new("ShaderNodeAttribute")
    speed.name = speed.attribute_name = "speed"
    ramp = nodes.new("ShaderNodeMapRange")  # clamps by default
    ramp.name = "foam"
    ramp.inputs["From Min"].default_value, ramp.inputs["From Max"].default_value = FOAM_SPEED
    links.new(speed.outputs["Fac"], ramp.inputs["Value"])
    foam = ramp.outputs["Result"]
    colour = nodes.new("ShaderNodeMixRGB")
    colour.inputs["Color1"].default_value = DEEP_COLOUR if deep else WATER_COLOUR
    colour.inputs["Color2"].default_value = FOAM_COLOUR
    links.new(foam, colour.inputs["Fac"])
    links.new(colour.outputs["Color"], bsdf.inputs["Base Color"])
    for socket, clear, foamy in (
        (next(n for n in ("Transmission Weight", "Transmission") if n in bsdf.inputs), clear, clear * (1.0 - FOAM_MIX)),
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
        if other is None and deep:
            other = nodes.new("ShaderNodeBsdfTransparent").outputs["BSDF"]
        elif other is None:
            other = nodes.new("ShaderNodeBsdfPrincipled")
            other.name = "skirt_deep"
            water_surface(other, deep=True)
            other = other.outputs["BSDF"]
        links.new(attr.outputs["Fac"], mix.inputs["Fac"])
        links.new(shader, mix.inputs[1])
        links.new(other, mix.inputs[2])
        shader = mix.outputs["Shader"]
    links.new(shader, output.inputs["Surface"])
    if deep:
        return mat
    # Inside the water, Volume Absorption: light loses red first, the more the deeper it goes, so shallow
    # water reads lighter and deep water darker and bluer.
    absorption = nodes.new("ShaderNodeVolumeAbsorption")
    absorption.name = "absorption"
    absorption.inputs["Color"].default_value = ABSORPTION_COLOUR
    absorption.inputs["Density"].default_value = absorption_density
    links.new(absorption.outputs["Volume"], output.inputs["Volume"])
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


# ------------------------------------------------------------------------------------- geometry-node trees


class Tree:
    """A node tree being built: `node(kind, name, **properties)`, `link(a, b)`, and `math`/`vec` helpers that take
    sockets or constants and return output sockets."""

    def __init__(self, tree):
        self.tree, self.nodes, self.links = tree, tree.nodes, tree.links

    def node(self, kind, name=None, **props):
        n = self.nodes.new(kind)
        if name:
            n.name = n.label = name
        for k, v in props.items():
            setattr(n, k, v)
        return n

    def link(self, a, b):
        self.links.new(a, b)

    def feed(self, socket, value):
        """Connects `value` (a socket) to `socket`, or sets it as its default (a constant)."""
        if isinstance(value, bpy.types.NodeSocket):
            self.link(value, socket)
        else:
            socket.default_value = value

    def math(self, op, a, b=0.0, c=0.0, clamp=False):
        n = self.node("ShaderNodeMath", operation=op, use_clamp=clamp)
        for i, v in enumerate((a, b, c)):
            self.feed(n.inputs[i], v)
        return n.outputs[0]

    def vec(self, op, a, b=None):
        n = self.node("ShaderNodeVectorMath", operation=op)
        self.feed(n.inputs[0], a)
        if b is not None:
            self.feed(n.inputs["Scale"] if op == "SCALE" else n.inputs[1], b)
        return n.outputs["Vector" if op not in ("DOT_PRODUCT", "LENGTH") else "Value"]

    def xyz(self, x=0.0, y=0.0, z=0.0):
        n = self.node("ShaderNodeCombineXYZ")
        for s, v in zip("XYZ", (x, y, z)):
            self.feed(n.inputs[s], v)
        return n.outputs[0]

    def separate(self, vector):
        n = self.node("ShaderNodeSeparateXYZ")
        self.feed(n.inputs[0], vector)
        return n.outputs["X"], n.outputs["Y"], n.outputs["Z"]

    def attribute(self, name, data_type="FLOAT"):
        n = self.node("GeometryNodeInputNamedAttribute", data_type=data_type)
        n.inputs["Name"].default_value = name
        return n.outputs["Attribute"]

    def store(self, geometry, name, value, data_type="FLOAT", domain="POINT"):
        n = self.node("GeometryNodeStoreNamedAttribute", f"store_{name}", data_type=data_type, domain=domain)
        self.link(geometry, n.inputs["Geometry"])
        n.inputs["Name"].default_value = name
        self.feed(n.inputs["Value"], value)
        return n.outputs["Geometry"]

    def frame(self, first, last):
        """The scene frame rounded to the nearest whole frame and clamped to [first, last]: motion blur
        evaluates subframes F ± shutter/2, which keep frame F's file."""
        t = self.node("GeometryNodeInputSceneTime").outputs["Frame"]
        return self.math("MINIMUM", self.math("MAXIMUM", self.math("ROUND", t), first), last)

    def join_strings(self, parts):
        """Join Strings over `parts` (constants or sockets) in order. Its multi-input socket takes links in the
        reverse of the order they are made (Blender 4.5), so they are made last to first."""
        join = self.node("GeometryNodeStringJoin")
        for part in reversed(parts):
            if not isinstance(part, bpy.types.NodeSocket):
                s = self.node("FunctionNodeInputString")
                s.string = part
                part = s.outputs[0]
            self.link(part, join.inputs["Strings"])
        return join.outputs["String"]

    def numbered_path(self, folder, prefix, first, last):
        """folder + prefix + "_" + the frame as 4 digits + ".ply": the frame + 10000 as text, less its first
        character."""
        digits = self.node("FunctionNodeValueToString")
        self.link(self.math("ADD", self.frame(first, last), 10000.0), digits.inputs["Value"])
        digits.inputs["Decimals"].default_value = 0
        sliced = self.node("FunctionNodeSliceString")
        self.link(digits.outputs[0], sliced.inputs["String"])
        sliced.inputs["Position"].default_value, sliced.inputs["Length"].default_value = 1, 4
        return self.join_strings([folder.rstrip("/") + "/" + prefix + "_", sliced.outputs[0], ".ply"])


def geometry_group(name):
    group = new_group(name, "GeometryNodeTree", [("NodeSocketGeometry", "Geometry")],
                      [("NodeSocketGeometry", "Geometry")])
    group.is_modifier = True
    return group, Tree(group)


def ply_properties(path):
    """The vertex property names of a PLY file's header."""
    with open(path, "rb") as f:
        header = f.read(4096).split(b"end_header")[0].decode("ascii", "replace")
    names, in_vertex = [], False
    for line in header.splitlines():
        w = line.split()
        if w and w[0] == "element":
            in_vertex = w[1] == "vertex"
        elif in_vertex and len(w) == 3 and w[0] == "property":
            names.append(w[2])
    return names


def sequence_tree(name, folder, prefix, first, last, properties):
    """A Geometry Nodes group that imports folder/prefix_NNNN.ply of the scene frame (Import PLY; the PLY's
    extra vertex properties arrive as FLOAT point attributes) and stores `velocity` (FLOAT_VECTOR, m/s) from
    vx, vy, vz when the file has them, so that Cycles blurs the geometry along it. Returns the group, its
    Tree and the output socket of the geometry so far."""
    group, t = geometry_group(name)
    importer = t.node("GeometryNodeImportPLY", "import")
    t.link(t.numbered_path(folder, prefix, first, last), importer.inputs["Path"])
    geometry = importer.outputs[0]
    if all(c in properties for c in ("vx", "vy", "vz")):
        velocity = t.xyz(t.attribute("vx"), t.attribute("vy"), t.attribute("vz"))
        geometry = t.store(geometry, "velocity", velocity, "FLOAT_VECTOR")
    return group, t, geometry


def finish(t, geometry, material=None):
    if material is not None:
        setter = t.node("GeometryNodeSetMaterial", "material")
        t.link(geometry, setter.inputs["Geometry"])
        setter.inputs["Material"].default_value = material
        geometry = setter.outputs["Geometry"]
    t.link(geometry, t.node("NodeGroupOutput").inputs[0])


def sequence_object(scene, root, name, group, material=None):
    """An object `name` (in a collection of that name) whose geometry is made by the node group: an empty mesh
    with a Geometry Nodes modifier `name`."""
    mesh = bpy.data.meshes.new(name)
    if material is not None:
        mesh.materials.append(material)
    obj = new_object(name, mesh, new_collection(scene, name), root)
    obj.modifiers.new(name, "NODES").node_group = group
    return obj
    return obj


def in_range(files, first, last):
    return sum(1 for f in files if first <= f <= last)


def relative_folder(files, first, blend):
    """The folder of the files, relative to the .blend ("//…"), so that a cache can move as a whole."""
    folder = os.path.dirname(files[first])
    return folder, bpy.path.relpath(folder, start=os.path.dirname(blend))


def cross_fade(t, geometry, meta, radius):
    """The near field's side of the seam with the cascade far field (cascades.json's `hole` and `walls`): `fade`
    = blend (0 over the tank's inner region, rising across each relaxation band to 1 at the walls), which the
    water material turns transparent as the far field, whose `fade` is 1 − blend, turns opaque; and the surface's
    points within SEAM_MARGIN particle radii of a banded wall deleted, so that its faces against the container's
    side walls (the box a tank's water makes) are never rendered. A side with no band keeps its water."""
    x, _, z = t.separate(t.node("GeometryNodeInputPosition").outputs[0])
    hole, walls = meta["hole"], meta["walls"]
    margin = SEAM_MARGIN * radius
    near = None
    for axis, v in ((0, x), (1, z)):
        lo, hi, wlo, whi = hole["min"][axis], hole["max"][axis], walls["min"][axis], walls["max"][axis]
        for width, wall, sign in ((lo - wlo, wlo, -1.0), (whi - hi, whi, 1.0)):
            if width > 1e-9:  # a side with no band: the water meets a real wall
                close = t.math("LESS_THAN", t.math("MULTIPLY", t.math("SUBTRACT", wall, v), sign), margin)
                near = close if near is None else t.math("MAXIMUM", near, close)
    if near is None:
        return geometry
    blend = blend_field(t, x, z, meta)
    geometry = t.store(geometry, "fade", blend)
    delete = t.node("GeometryNodeDeleteGeometry", "seam_trim", domain="POINT")
    t.link(geometry, delete.inputs["Geometry"])
    t.link(near, delete.inputs["Selection"])
    return delete.outputs["Geometry"]


def surface_foam(t, geometry, whitewater, first, last, blend, radius):
    """Foam on the water surface: the frame's whitewater file imported beside the surface, its foam particles
    (type 1) kept, and each surface point's `foam` = 1 − d/(SURFACE_FOAM_REACH r), clamped to [0, 1], d the
    distance to the nearest foam particle (Geometry Proximity): the water material's whitecap mix
    (`whitecaps`, as on the far field) whitens the surface where the whitewater's foam floats. A frame with no
    foam particle has no foam: Geometry Proximity to an empty point set reads distance 0, so the ramp is
    multiplied by its `Is Valid`."""
    _, rel = relative_folder(whitewater, first, blend)
    importer = t.node("GeometryNodeImportPLY", "foam_import")
    t.link(t.numbered_path(rel, "whitewater", first, last), importer.inputs["Path"])
    keep = t.node("GeometryNodeSeparateGeometry", "foam_only", domain="POINT")
    t.link(importer.outputs[0], keep.inputs["Geometry"])
    is_foam = t.math("LESS_THAN", t.math("ABSOLUTE", t.math("SUBTRACT", t.attribute("type"), 1.0)), 0.5)
    t.link(is_foam, keep.inputs["Selection"])
    near = t.node("GeometryNodeProximity", "foam_proximity", target_element="POINTS")
    t.link(keep.outputs["Selection"], near.inputs[0])
    reach = SURFACE_FOAM_REACH * radius
    foam = t.math("SUBTRACT", 1.0, t.math("DIVIDE", near.outputs["Distance"], reach), clamp=True)
    return t.store(geometry, "foam", t.math("MULTIPLY", foam, near.outputs["Is Valid"]))


def add_sequence_water(scene, root, surfaces, first, last, blend, material, cascades=None, radius=0.0,
                       whitewater=None):
    """The water surface: one object `water` whose Geometry Nodes import surface/surface_NNNN.ply of the scene
    frame (group `hysph_water`); the PLY's normals become custom normals, vx vy vz the `velocity`, `speed` stays
    a FLOAT point attribute (the foam ramp of the water material). With a cascade far field, the surface fades
    into it over the relaxation bands and loses its faces against the walls (cross_fade); with whitewater, its
    foam particles whiten the surface (surface_foam)."""
    folder, rel = relative_folder(surfaces, first, blend)
    group, t, geometry = sequence_tree("hysph_water", rel, "surface", first, last, ply_properties(surfaces[first]))
    if cascades:
        geometry = cross_fade(t, geometry, cascades, radius)
    if whitewater:
        geometry = surface_foam(t, geometry, whitewater, first, last, blend, radius)
    smooth = t.node("GeometryNodeSetShadeSmooth")
    t.link(geometry, smooth.inputs["Geometry"])
    finish(t, smooth.outputs["Geometry"], material)
    sequence_object(scene, root, "water", group, material)
    print(f"import.py: water: {in_range(surfaces, first, last)} surface meshes loaded by geometry nodes from {folder}, frames "
          f"{first}-{last}")


def add_sequence_ocean(scene, root, oceans, first, last, blend, material):
    """The far field from ocean/ocean_NNNN.ply (the `ocean` stage's meshes): one object `ocean` loaded like the
    water, with the water material; `foam` and `blend` arrive as point attributes, `fade` = 1 − blend is
    stored for the material's skirt."""
    folder, rel = relative_folder(oceans, first, blend)
    props = ply_properties(oceans[first])
    group, t, geometry = sequence_tree("hysph_ocean", rel, "ocean", first, last, props)
    if "blend" in props:
        geometry = t.store(geometry, "fade", t.math("SUBTRACT", 1.0, t.attribute("blend")))
    finish(t, geometry, material)
    sequence_object(scene, root, "ocean", group, material)
    print(f"import.py: ocean: {in_range(oceans, first, last)} far-field meshes loaded by geometry nodes from {folder}, frames "
          f"{first}-{last}")


def whitewater_radius(t, base):
    """The field radius = base × WHITEWATER_SIZE[type] × (½ + ½ min(age / WHITEWATER_GROW, 1)): spray, foam
    and bubbles each their own size, and every particle grows from half its size as it ages."""
    kind = t.attribute("type")
    size = WHITEWATER_SIZE[0]
    for k in (1, 2):  # + (size_k − size_0) where type == k
        size = t.math("MULTIPLY_ADD", t.math("COMPARE", kind, float(k), 0.1), WHITEWATER_SIZE[k] - WHITEWATER_SIZE[0],
                      size)
    grow = t.math("MULTIPLY_ADD", t.math("DIVIDE", t.attribute("age"), WHITEWATER_GROW, clamp=True), 0.5, 0.5)
    return t.math("MULTIPLY", t.math("MULTIPLY", size, grow), base)


def add_sequence_whitewater(scene, root, files, first, last, blend, base):
    """The whitewater: one object `whitewater` whose Geometry Nodes (group `hysph_whitewater`) import
    whitewater/whitewater_NNNN.ply of the scene frame and make its vertices a point cloud (Mesh to Points;
    Cycles renders points as spheres) of radius by type and age (whitewater_radius), with `velocity` (motion
    blur), `type` (INT: 0 spray, 1 foam, 2 bubble), `age` and `life`; split by type into two point clouds, each
    an instance so that it keeps its material: `whitewater_foam` (spray and foam) and `whitewater_bubbles`."""
    folder, rel = relative_folder(files, first, blend)
    group, t, geometry = sequence_tree("hysph_whitewater", rel, "whitewater", first, last, ply_properties(files[first]))
    geometry = t.store(geometry, "type", t.math("ROUND", t.attribute("type")), "INT")
    points = t.node("GeometryNodeMeshToPoints", "points")
    t.link(geometry, points.inputs["Mesh"])
    t.link(whitewater_radius(t, base), points.inputs["Radius"])
    split = t.node("GeometryNodeSeparateGeometry", "split", domain="POINT")
    t.link(points.outputs["Points"], split.inputs["Geometry"])
    t.link(t.math("GREATER_THAN", t.attribute("type"), 1.5), split.inputs["Selection"])
    instances = t.node("GeometryNodeGeometryToInstance")
    for output, material in zip(("Inverted", "Selection"), whitewater_materials()):
        setter = t.node("GeometryNodeSetMaterial", material.name)
        setter.inputs["Material"].default_value = material
        t.link(split.outputs[output], setter.inputs["Geometry"])
        t.link(setter.outputs["Geometry"], instances.inputs["Geometry"])
    finish(t, instances.outputs["Instances"])
    sequence_object(scene, root, "whitewater", group)
    print(
        f"import.py: whitewater: {in_range(files, first, last)} diffuse particle files loaded by geometry nodes from {folder}, "
        f"frames {first}-{last}, points of radius {base * min(WHITEWATER_SIZE) / 2:.4g}-{base * max(WHITEWATER_SIZE):.4g} m"
    )


def add_sequence_particles(scene, root, files, first, last, blend, radius):
    """The simulation's particles: one object `particles` whose Geometry Nodes (group `hysph_particles`) import
    sim/frame_NNNN.ply of the scene frame as a point cloud of spheres of the particle radius, every PLY property
    a FLOAT point attribute (density, and guide_weight, vorticity, omega_x … where the frames carry them) and
    vx vy vz the `velocity`. It shows in the viewport and is left out of renders: a look at the guide's weight
    or the vorticity, which a material's Attribute node can read."""
    folder, rel = relative_folder(files, first, blend)
    properties = ply_properties(files[first])
    group, t, geometry = sequence_tree("hysph_particles", rel, "frame", first, last, properties)
    points = t.node("GeometryNodeMeshToPoints", "points")
    t.link(geometry, points.inputs["Mesh"])
    points.inputs["Radius"].default_value = radius
    finish(t, points.outputs["Points"])
    obj = sequence_object(scene, root, "particles", group)
    obj.hide_render = True
    extra = [p for p in properties if p not in ("x", "y", "z", "vx", "vy", "vz")]
    print(
        f"import.py: particles: {in_range(files, first, last)} frames loaded by geometry nodes from {folder}, "
        f"frames {first}-{last}, attributes {', '.join(extra)} (viewport only)"
    )


# ------------------------------------------------------------------------ the far field from EXR cascades


def read_cascades(cache):
    """ocean/cascades.json (docs/blender.md, "The far field from cascades"), or None when there is none."""
    path = os.path.join(cache, "ocean", "cascades.json")
    if not os.path.isfile(path):
        return None
    with open(path) as f:
        meta = json.load(f)
    if meta.get("format") != 1:
        raise ValueError(f"{path}: format {meta.get('format')}, this import.py reads format 1")
    for c in range(len(meta["cascades"])):
        first = os.path.join(cache, "ocean", cascade_file(meta, c, 1))
        if not os.path.isfile(first):
            raise ValueError(f"{path}: cascade {c}: no {first}")
    return meta


def cascade_file(meta, cascade, frame):
    return meta["file"].format(cascade=cascade, frame=frame)


def polar_grid(centre, inner, outer, segments):
    """A disc of rings around `centre` (x, z) on y = 0, out to radius `outer`: rings `inner` apart out to the
    radius where a segment is `inner` long, then each ring 1 + 2π/segments times the last (cells stay about
    square), so the vertex density falls with the distance from the centre. (vertices, quads, triangles)."""
    step = 2.0 * math.pi / segments
    r_even = inner / step
    radii = [inner * k for k in range(1, max(2, int(r_even / inner)) + 1)]
    while radii[-1] < outer:
        radii.append(radii[-1] * (1.0 + step))
    radii[-1] = outer
    r = np.repeat(np.array(radii), segments)
    a = np.tile(np.arange(segments) * step, len(radii))
    verts = np.zeros((1 + len(r), 3), np.float32)
    verts[0] = (centre[0], 0.0, centre[1])
    verts[1:, 0] = centre[0] + r * np.cos(a)
    verts[1:, 2] = centre[1] + r * np.sin(a)
    j = np.arange(segments)
    tris = np.stack([np.zeros(segments, int), 1 + (j + 1) % segments, 1 + j], axis=1)
    rings = np.arange(len(radii) - 1)[:, None] * segments
    inner_ring, nxt = 1 + rings + j[None, :], 1 + rings + ((j + 1) % segments)[None, :]
    # Both wound clockwise in (x, z), so their normals point up (+y, as x × z = −y).
    quads = np.stack([inner_ring, nxt, nxt + segments, inner_ring + segments], axis=-1).reshape(-1, 4)
    return verts, quads, tris


def grid_mesh(name, verts, quads, tris):
    mesh = bpy.data.meshes.new(name)
    faces = [tuple(q) for q in quads.tolist()] + [tuple(t) for t in tris.tolist()]
    mesh.from_pydata(verts.tolist(), [], faces)
    mesh.polygons.foreach_set("use_smooth", np.ones(len(mesh.polygons), bool))
    mesh.update()
    return mesh


def band(t, v, hole_lo, hole_hi, wall_lo, wall_hi):
    """0 inside [hole_lo, hole_hi], rising linearly to 1 at the walls and beyond (one axis)."""
    below = t.math("DIVIDE", t.math("SUBTRACT", hole_lo, v), max(hole_lo - wall_lo, 1e-6), clamp=True)
    above = t.math("DIVIDE", t.math("SUBTRACT", v, hole_hi), max(wall_hi - hole_hi, 1e-6), clamp=True)
    return t.math("MAXIMUM", below, above)


def blend_field(t, x, z, meta):
    """`blend` of cascades.json's layout at (x, z): per axis 0 over the `hole`, rising to 1 at the `walls` and
    beyond (band), the larger of x's and z's."""
    hole, walls = meta["hole"], meta["walls"]
    return t.math("MAXIMUM", band(t, x, hole["min"][0], hole["max"][0], walls["min"][0], walls["max"][0]),
                  band(t, z, hole["min"][1], hole["max"][1], walls["min"][1], walls["max"][1]))


def cascade_tree(meta, images, centre, segments, fps):
    """The Geometry Nodes group `hysph_ocean_cascades`: every vertex (x, level, z) of the far-field disc is moved
    by the sum over the cascades of their displacement (Image Texture of the cascade's EXR sequence at
    u = (x cos α + z sin α)/size + ½/N, v = (−x sin α + z cos α)/size + ½/N for its rotation α, Repeat, Linear; the scene frame clamped to the cascade frames) to
    (x + Dx, level + eta, z + Dz); each cascade is faded out with the distance from the disc's centre where the
    disc's vertex spacing passes size/16 (to size/8), so that far vertices do not alias the waves. Stored:
    `jacobian` = 1 + Σ A, `foam` (0 at foam_threshold, 1 at 0.1 below it), `blend` (0 over the hole, 1 at the
    walls and beyond) and `fade` = 1 − blend, `velocity` (the central difference of the displacement between
    the neighbouring frames, m/s). Points with blend = 0 are deleted: the hole over the tank's inner region."""
    group, t = geometry_group("hysph_ocean_cascades")
    geometry = t.node("NodeGroupInput").outputs[0]
    x, _, z = t.separate(t.node("GeometryNodeInputPosition").outputs[0])
    frames = int(meta["frames"])
    frame = t.frame(1, frames)
    prev_frame, next_frame = t.math("MAXIMUM", t.math("SUBTRACT", frame, 1.0), 1.0), t.math(
        "MINIMUM", t.math("ADD", frame, 1.0), float(frames))
    dist = t.vec("LENGTH", t.vec("SUBTRACT", t.xyz(x, 0.0, z), (centre[0], 0.0, centre[1])))
    spacing = t.math("MULTIPLY", dist, 2.0 * math.pi / segments)
    disp, ahead, behind, jac = None, None, None, None
    for c, (cascade, image) in enumerate(zip(meta["cascades"], images)):
        size, n = float(cascade["size"]), int(cascade["n"])
        # The map's axes are turned by its rotation α: u = (x cos α + z sin α)/L + ½/N, v = (−x sin α + z cos α)/L + ½/N.
        turn = math.radians(float(cascade.get("rotation", 0.0)))
        cos, sin = math.cos(turn) / size, math.sin(turn) / size
        u = t.math("MULTIPLY_ADD", x, cos, t.math("MULTIPLY_ADD", z, sin, 0.5 / n))
        v = t.math("MULTIPLY_ADD", x, -sin, t.math("MULTIPLY_ADD", z, cos, 0.5 / n))
        uv = t.xyz(u, v)
        # 1 while the spacing is below size/16, 0 from size/8 on.
        keep = t.math("DIVIDE", t.math("SUBTRACT", size / 8.0, spacing), size / 16.0, clamp=True)
        looked = []
        for f in (frame, next_frame, prev_frame):
            tex = t.node("GeometryNodeImageTexture", f"cascade_{c}" if f is frame else None,
                         interpolation="Linear", extension="REPEAT")
            tex.inputs["Image"].default_value = image
            t.link(uv, tex.inputs["Vector"])
            t.link(f, tex.inputs["Frame"])
            looked.append((t.vec("SCALE", tex.outputs["Color"], keep), tex.outputs["Alpha"]))
        (d, a), (d_next, _), (d_prev, _) = looked
        a = t.math("MULTIPLY", a, keep)
        disp = d if disp is None else t.vec("ADD", disp, d)
        ahead = d_next if ahead is None else t.vec("ADD", ahead, d_next)
        behind = d_prev if behind is None else t.vec("ADD", behind, d_prev)
        jac = a if jac is None else t.math("ADD", jac, a)
    blend = blend_field(t, x, z, meta)
    geometry = t.store(geometry, "blend", blend)
    geometry = t.store(geometry, "fade", t.math("SUBTRACT", 1.0, blend))
    jacobian = t.math("ADD", jac, 1.0)
    geometry = t.store(geometry, "jacobian", jacobian)
    threshold = float(meta["foam_threshold"])
    geometry = t.store(geometry, "foam", t.math("DIVIDE", t.math("SUBTRACT", threshold, jacobian), 0.1, clamp=True))
    # Central difference over the frames either side (one-sided at the ends), in m/s.
    span = t.math("SUBTRACT", next_frame, prev_frame)
    rate = t.math("DIVIDE", fps, t.math("MAXIMUM", span, 1.0))
    velocity = t.vec("SCALE", t.vec("SUBTRACT", ahead, behind), rate)
    geometry = t.store(geometry, "velocity", velocity, "FLOAT_VECTOR")
    move = t.node("GeometryNodeSetPosition", "displace")
    t.link(geometry, move.inputs["Geometry"])
    t.link(disp, move.inputs["Offset"])
    delete = t.node("GeometryNodeDeleteGeometry", "hole", domain="POINT")
    t.link(move.outputs["Geometry"], delete.inputs["Geometry"])
    t.link(t.math("LESS_THAN", t.attribute("blend"), 1e-6), delete.inputs["Selection"])
    return group, t, delete.outputs["Geometry"]


def add_cascade_ocean(scene, root, cache, blend, meta, material, camera_position, resolved):
    """The far field as render-time displacement of the `ocean` stage's EXR cascades: one object `ocean`, a disc
    of rings (polar_grid) at the still level centred below the camera out to OCEAN_RADIUS, displaced by the
    group `hysph_ocean_cascades` (cascade_tree), with the water material (whitecaps from `foam`, the skirt
    from `fade`). Each cascade is one image sequence `ocean_c<C>` (relative to the .blend, Non-Color,
    alpha channel-packed: A is the Jacobian part, not coverage)."""
    images = []
    for c in range(len(meta["cascades"])):
        path = os.path.join(cache, "ocean", cascade_file(meta, c, 1))
        image = bpy.data.images.load(path)
        image.name = f"ocean_c{c}"
        image.filepath = bpy.path.relpath(path, start=os.path.dirname(blend))
        image.source = "SEQUENCE"
        image.colorspace_settings.name = "Non-Color"
        image.alpha_mode = "CHANNEL_PACKED"
        images.append(image)
    centre = (camera_position[0], camera_position[2])
    inner = min(float(c["size"]) / int(c["n"]) for c in meta["cascades"])
    verts, quads, tris = polar_grid(centre, inner, OCEAN_RADIUS, OCEAN_SEGMENTS)
    verts[:, 1] = float(meta["level"])
    group, t, geometry = cascade_tree(meta, images, centre, OCEAN_SEGMENTS, float(meta["fps"]))
    finish(t, geometry, material)
    mesh = grid_mesh("ocean", verts, quads, tris)
    mesh.materials.append(material)
    obj = new_object("ocean", mesh, new_collection(scene, "ocean"), root)
    obj.modifiers.new("ocean", "NODES").node_group = group
    fps = float(resolved["simulation"]["fps"])
    if abs(float(meta["fps"]) - fps) > 1e-6:
        print(f"import.py: warning: cascades.json fps {meta['fps']} differs from the scene's {fps}")
    print(
        f"import.py: ocean: {len(images)} EXR cascades × {meta['frames']} frames displacing a disc of "
        f"{len(verts)} vertices out to {OCEAN_RADIUS:g} m (rings from {inner:.3g} m)"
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
        # Motion blur: the velocity grid (m/s). The name is only accepted once the original data block's
        # own grids are loaded (4.5), not the evaluated copy's read above.
        vol.grids.load()
        vol.velocity_grid = "velocity"
        vol.velocity_unit = "SECOND"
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
    data.clip_start, data.clip_end = 0.01, 2.0 * OCEAN_RADIUS
    data.dof.use_dof = False  # depth of field off (the shot camera is a pinhole unless turned on)
    obj = new_object("camera", data, scene.collection, root)
    # Blender cameras look along local −z with local +y up.
    m = Matrix((right, up, -forward)).transposed().to_4x4()
    m.translation = pos
    obj.matrix_basis = m
    scene.camera = obj
    return pos


def sun_direction():
    """The unit vector towards the sun in Blender's world (z up) for SUN_ELEVATION and SUN_ROTATION, the way
    the Nishita Sky Texture places its sun (checked on 4.5 by rendering the sky's sun disc at the centre of
    a camera aimed along this vector)."""
    e, r = math.radians(SUN_ELEVATION), math.radians(SUN_ROTATION)
    return Vector((math.cos(e) * math.sin(r), math.cos(e) * math.cos(r), math.sin(e)))


def add_light_and_world(scene):
    """A procedural Nishita sky (Sky Texture; its own sun disc off) and a sun lamp shining from where the
    sky puts its sun (sun_direction), with the sky's sun size as its angle: the sky lights the scene, the
    lamp makes the sun's sharp shadows and highlights."""
    sun = bpy.data.lights.new("sun", "SUN")
    sun.energy = SUN_STRENGTH
    sun.angle = math.radians(0.545)
    sun.color = (1.0, 0.97, 0.92)
    obj = bpy.data.objects.new("sun", sun)
    scene.collection.objects.link(obj)
    obj.rotation_mode = "QUATERNION"
    obj.rotation_quaternion = sun_direction().to_track_quat("Z", "Y")  # a sun shines along its local −z
    world = scene.world or bpy.data.worlds.new("world")
    scene.world = world
    world.use_nodes = True
    nodes = world.node_tree.nodes
    bg = next(n for n in nodes if n.type == "BACKGROUND")
    sky = nodes.new("ShaderNodeTexSky")
    sky.name = "sky"
    # The Nishita model (4.x); 5.0 calls its successor MULTIPLE_SCATTERING.
    kinds = [item.identifier for item in sky.bl_rna.properties["sky_type"].enum_items]
    sky.sky_type = "NISHITA" if "NISHITA" in kinds else "MULTIPLE_SCATTERING"
    sky.sun_disc = False
    sky.sun_size = sun.angle
    sky.sun_elevation, sky.sun_rotation = math.radians(SUN_ELEVATION), math.radians(SUN_ROTATION)
    sky.altitude = 10.0
    world.node_tree.links.new(sky.outputs["Color"], bg.inputs["Color"])
    bg.inputs["Strength"].default_value = SKY_STRENGTH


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
    scene.frame_step = args.step
    # Motion blur (shutter ½ frame of the scene's fps): the water, the far field and the whitewater from
    # their `velocity` attribute, the volume from its velocity grid, the bodies from their keyframes.
    scene.render.use_motion_blur = True
    scene.render.motion_blur_shutter = 0.5
    # OpenImageDenoise on the final render (with albedo and normal passes).
    scene.cycles.use_denoising = True
    scene.cycles.denoiser = "OPENIMAGEDENOISE"
    scene.cycles.denoising_input_passes = "RGB_ALBEDO_NORMAL"
    scene.view_settings.view_transform = "AgX"
    # Light paths: up to 8 bounces (2 diffuse, 3 glossy, 8 transmission, 4 transparent) and no caustics
    # (diffuse → glossy or refractive paths): 20 % less time per sample on the lighthouse shot than Cycles'
    # defaults.
    cycles = scene.cycles
    cycles.max_bounces, cycles.diffuse_bounces, cycles.glossy_bounces = 8, 2, 3
    cycles.transmission_bounces, cycles.volume_bounces, cycles.transparent_max_bounces = 8, 0, 4
    cycles.caustics_reflective = cycles.caustics_refractive = False
    cycles.blur_glossy = 1.0
    scene.render.use_persistent_data = True  # the static objects' BVH is kept between frames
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
    cascades = read_cascades(cache)
    oceans = {} if cascades else numbered_files(os.path.join(cache, "ocean"), "ocean", "ply")
    whitewater = numbered_files(os.path.join(cache, "whitewater"), "whitewater", "ply")
    if args.no_whitewater:
        whitewater = {}
    frames = numbered_files(os.path.join(cache, "sim"), "frame", "ply") if args.particles else {}
    if args.particles and not frames:
        raise ValueError(f"{cache}/sim: no frame_NNNN.ply for --particles (run `hysph sim`)")
    if not surfaces and not vdbs:
        raise ValueError(f"{cache}: no surface/surface_NNNN.ply and no vdb/fluid_NNNN.vdb")
    first, last = frame_range(args.frames, surfaces or vdbs)
    wanted = range(first, last + 1, args.step)
    # Every rendered frame's file must exist (with --step S, every S-th from the first).
    for files, what in ((surfaces, "surface"), (oceans, "ocean"), (whitewater, "whitewater"), (frames, "sim")):
        missing = [f for f in wanted if f not in files]
        if files and missing:
            raise ValueError(f"{cache}/{what}: frames {missing} missing for the range {first}-{last} "
                             f"(run `hysph {what}`)")

    os.makedirs(os.path.dirname(blend), exist_ok=True)
    bpy.context.preferences.filepaths.save_version = 0  # no scene.blend1 backup
    clear_scene()
    bpy.ops.wm.save_as_mainfile(filepath=blend)  # so that "//" paths resolve from here on
    scene = bpy.context.scene
    root = bpy.data.objects.new("hysph_root", None)
    scene.collection.objects.link(root)
    root.rotation_euler = (math.pi / 2, 0.0, 0.0)  # hysph y up → Blender z up: (x, y, z) ↦ (x, −z, y)

    camera = add_camera(scene, root, resolved, args.resolution[0] / args.resolution[1])
    # The near-field surface's material; with a far field, the sea's darker water, and the far field's own.
    material = water_material(absorption_density=SEA_ABSORPTION_DENSITY if cascades or oceans else ABSORPTION_DENSITY)
    deep = water_material(deep=True)  # the far field's
    if surfaces:
        if args.water == "stream":
            radius = float(resolved["simulation"]["particle_radius"])
            add_sequence_water(scene, root, surfaces, first, last, blend, material, cascades, radius, whitewater)
        else:
            add_water(scene, root, surfaces, first, last, material)
    if cascades:
        add_cascade_ocean(scene, root, cache, blend, cascades, deep, camera, resolved)
    elif oceans:
        if args.water == "stream":
            add_sequence_ocean(scene, root, oceans, first, last, blend, deep)
        else:
            add_water(scene, root, oceans, first, last, deep, "ocean", "ocean")
    if whitewater:  # loaded by geometry nodes in both modes: many small files per second of shot
        base = WHITEWATER_RADIUS * float(resolved["simulation"]["particle_radius"])
        add_sequence_whitewater(scene, root, whitewater, first, last, blend, base)
    if frames:
        radius = float(resolved["simulation"]["particle_radius"])
        add_sequence_particles(scene, root, frames, first, last, blend, radius)
    # The export's `density` grid is the water volume fraction φ (1 inside, ½ at the surface), so
    # --volume-density is the volume's density inside the water.
    add_volume(scene, root, vdbs, cache, blend, args.volume_density)
    add_set(scene, root, resolved)
    add_bodies(scene, root, cache)
    add_light_and_world(scene)
    setup_render(scene, resolved, first, last, args)
    bpy.ops.wm.save_mainfile(compress=True)
    print(f"import.py: wrote {blend} (Blender {bpy.app.version_string}, frames {first}-{last}, step {args.step})")


def script_args():
    """The script's arguments: after `--` (blender --python script.py -- …, or python script.py -- …), else all
    of them (python script.py …)."""
    return sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]


if __name__ == "__main__":
    try:
        main(script_args())
    except Exception as e:  # Blender exits 0 after a failed script unless told otherwise
        import traceback

        traceback.print_exc()
        print(f"import.py: error: {e}", file=sys.stderr)
        sys.exit(1)
