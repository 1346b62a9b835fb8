"""Renders a scene made by import.py to PNG frames with Cycles on the CPU (docs/blender.md).

    blender -b OUT/<scene>/blend/scene.blend --python pipeline/blender/render.py -- --out DIR \
        [--frames A-B] [--samples N] [--resolution W H] [--threads N] [--hide COLLECTION ...] [--no-motion-blur]

Writes DIR/render_0001.png … (frame numbers as in the cache), each to a temporary name renamed into place.
"""

import argparse
import os
import sys
import time

import bpy


def parse_args(argv):
    p = argparse.ArgumentParser(prog="render.py", description=__doc__.split("\n")[0])
    p.add_argument("--out", required=True, help="folder for render_NNNN.png")
    p.add_argument("--frames", help="A-B (default: the scene's frame range)")
    p.add_argument("--samples", type=int, help="Cycles samples (default: as saved by import.py)")
    p.add_argument("--resolution", type=int, nargs=2, metavar=("W", "H"))
    p.add_argument("--threads", type=int, help="render threads (default: all cores)")
    p.add_argument(
        "--no-motion-blur", action="store_true",
        help="render without motion blur (import.py turns it on; the water blurs along its `velocity`)",
    )
    p.add_argument(
        "--hide", action="append", default=[], metavar="COLLECTION",
        help="leave a collection out of the render: water, volume or set (repeatable)",
    )
    return p.parse_args(argv)


def run_handlers():
    """Runs the .blend's hysph text blocks (the water loader), which Blender does not run on its own unless the
    file's scripts are trusted."""
    for text in bpy.data.texts:
        if text.name.startswith("hysph_"):
            exec(compile(text.as_string(), text.name, "exec"), {"__name__": text.name[:-3]})


def main(argv):
    args = parse_args(argv)
    run_handlers()
    scene = bpy.context.scene
    if args.frames:
        a, _, b = args.frames.partition("-")
        first, last = int(a), int(b or a)
    else:
        first, last = scene.frame_start, scene.frame_end
    if args.samples:
        scene.cycles.samples = args.samples
    if args.resolution:
        scene.render.resolution_x, scene.render.resolution_y = args.resolution
        scene.render.resolution_percentage = 100
    if args.threads:
        scene.render.threads_mode = "FIXED"
        scene.render.threads = args.threads
    for name in args.hide:
        if name not in bpy.data.collections:
            raise ValueError(f"--hide {name}: no such collection (have {list(bpy.data.collections.keys())})")
        bpy.data.collections[name].hide_render = True
    scene.render.use_motion_blur = not args.no_motion_blur
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    import _cycles

    if not getattr(_cycles, "with_openimagedenoise", False):  # Debian's 3.4 fails to render otherwise
        scene.cycles.use_denoising = False
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGB"
    scene.render.use_file_extension = True

    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    for frame in range(first, last + 1):
        start = time.time()
        scene.frame_set(frame)
        final = os.path.join(out, f"render_{frame:04d}.png")
        tmp = os.path.join(out, f".render_{frame:04d}.tmp-{os.getpid()}.png")
        scene.render.filepath = tmp
        bpy.ops.render.render(write_still=True)
        if not os.path.isfile(tmp):
            raise RuntimeError(f"frame {frame}: Blender wrote no image")
        os.replace(tmp, final)
        blur = "on" if scene.render.use_motion_blur else "off"
        print(f"render.py: frame {frame} → {final} ({time.time() - start:.1f} s, motion blur {blur})")


if __name__ == "__main__":
    try:
        main(sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else [])
    except Exception as e:  # Blender exits 0 after a failed script unless told otherwise
        import traceback

        traceback.print_exc()
        print(f"render.py: error: {e}", file=sys.stderr)
        sys.exit(1)
