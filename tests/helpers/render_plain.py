"""Renders frames of a .blend the plain way, in a fresh bpy process with the file's scripts disabled: opens it,
sets the output (PNG, DIR/frame_NNNN.png), the resolution and the samples, and calls
bpy.ops.render.render(animation=True) over the frames. Nothing from the .blend runs, so the sequences must
load through the .blend's own data (geometry nodes, image sequences).

    target/blender-venv/bin/python tests/helpers/render_plain.py BLEND DIR FIRST LAST W H SAMPLES
"""

import os
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
blend, out = args[0], os.path.abspath(args[1])
first, last, w, h, samples = (int(a) for a in args[2:7])
bpy.context.preferences.filepaths.use_scripts_auto_execute = False
bpy.ops.wm.open_mainfile(filepath=blend, load_ui=False, use_scripts=False)
scene = bpy.context.scene
scene.frame_start, scene.frame_end, scene.frame_step = first, last, 1
scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = w, h, 100
scene.cycles.samples = samples
scene.render.image_settings.file_format = "PNG"
scene.render.image_settings.color_mode = "RGB"
scene.render.filepath = os.path.join(out, "frame_####")
bpy.ops.render.render(animation=True)
print(f"RENDER_PLAIN texts={len(bpy.data.texts)} handlers={len(bpy.app.handlers.frame_change_pre)}")
