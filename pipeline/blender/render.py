"""Renders a scene made by import.py to PNG frames with Cycles on the CPU, and optionally assembles them into an
H.264 MP4 with ffmpeg (docs/blender.md). Blender 4.5 as the Python module bpy:

    target/blender-venv/bin/python pipeline/blender/render.py -- --blend OUT/<scene>/blend/scene.blend \
        --out DIR [--frames A-B] [--step S] [--samples N] [--resolution W H] [--threads N] \
        [--hide COLLECTION ...] [--no-motion-blur] [--no-denoise] [--mp4 PATH] [--fps F]

(or `blender -b scene.blend --python pipeline/blender/render.py -- --out DIR …`, the .blend then being the
open file). Runs no script from the .blend: the sequences load through geometry nodes. Writes
DIR/render_NNNN.png (the scene's frame numbers), each to a temporary name renamed into place; with --mp4,
PATH from those PNGs at --fps (default: the scene's fps / step), `-pix_fmt yuv420p`.
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

import bpy


def parse_args(argv):
    p = argparse.ArgumentParser(prog="render.py", description=__doc__.split("\n")[0])
    p.add_argument("--blend", help="the .blend to open (needed when bpy runs as a module)")
    p.add_argument("--out", required=True, help="folder for render_NNNN.png")
    p.add_argument("--frames", help="A-B (default: the scene's frame range)")
    p.add_argument("--step", type=int, help="render every S-th frame from A (default: the scene's frame step)")
    p.add_argument("--samples", type=int, help="Cycles samples (default: as saved by import.py)")
    p.add_argument("--resolution", type=int, nargs=2, metavar=("W", "H"))
    p.add_argument("--threads", type=int, help="render threads (default: all cores)")
    p.add_argument(
        "--no-motion-blur", action="store_true",
        help="render without motion blur (import.py turns it on; the water blurs along its `velocity`)",
    )
    p.add_argument("--no-denoise", action="store_true", help="render without OpenImageDenoise (on by default)")
    p.add_argument(
        "--hide", action="append", default=[], metavar="COLLECTION",
        help="leave a collection out of the render: water, ocean, whitewater, volume, bodies or set (repeatable)",
    )
    p.add_argument("--mp4", help="also assemble the rendered PNGs into this H.264 MP4 (ffmpeg)")
    p.add_argument("--fps", type=float, help="the MP4's frame rate (default: the scene's fps / step)")
    return p.parse_args(argv)


def assemble_mp4(frames, fps, path):
    """The PNGs `frames` (in order) as an H.264 MP4 at `fps`, through a folder of numbered links."""
    ffmpeg = shutil.which("ffmpeg")
    if ffmpeg is None:
        raise RuntimeError("no ffmpeg: pipeline/setup.sh installs Debian's ffmpeg")
    path = os.path.abspath(path)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for i, png in enumerate(frames):
            os.symlink(os.path.abspath(png), os.path.join(tmp, f"{i:05d}.png"))
        part = path + ".part.mp4"
        cmd = [
            ffmpeg, "-y", "-loglevel", "error", "-framerate", f"{fps:g}", "-i", os.path.join(tmp, "%05d.png"),
            "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "18",
            "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", part,
        ]
        subprocess.run(cmd, check=True)
        os.replace(part, path)
    print(f"render.py: {len(frames)} frames at {fps:g} fps → {path} ({os.path.getsize(path) / 1e6:.2f} MB)")


def main(argv):
    args = parse_args(argv)
    if args.blend:
        bpy.ops.wm.open_mainfile(filepath=os.path.abspath(args.blend), load_ui=False, use_scripts=False)
    elif not bpy.data.filepath:
        raise ValueError("no .blend: give --blend PATH")
    scene = bpy.context.scene
    if args.frames:
        a, _, b = args.frames.partition("-")
        first, last = int(a), int(b or a)
    else:
        first, last = scene.frame_start, scene.frame_end
    step = args.step or scene.frame_step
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

    if args.no_denoise or not getattr(_cycles, "with_openimagedenoise", False):
        scene.cycles.use_denoising = False
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGB"
    scene.render.use_file_extension = True

    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    written, start_all = [], time.time()
    for frame in range(first, last + 1, step):
        start = time.time()
        scene.frame_set(frame)
        final = os.path.join(out, f"render_{frame:04d}.png")
        tmp = os.path.join(out, f".render_{frame:04d}.tmp-{os.getpid()}.png")
        scene.render.filepath = tmp
        bpy.ops.render.render(write_still=True)
        if not os.path.isfile(tmp):
            raise RuntimeError(f"frame {frame}: Blender wrote no image")
        os.replace(tmp, final)
        written.append(final)
        blur = "on" if scene.render.use_motion_blur else "off"
        denoise = "on" if scene.cycles.use_denoising else "off"
        print(f"render.py: frame {frame} → {final} ({time.time() - start:.1f} s, motion blur {blur}, "
              f"denoising {denoise})")
    print(f"render.py: {len(written)} frames in {time.time() - start_all:.1f} s")
    if args.mp4:
        fps = args.fps or scene.render.fps / scene.render.fps_base / step
        assemble_mp4(written, fps, args.mp4)


if __name__ == "__main__":
    try:
        main(sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:])
    except Exception as e:  # Blender exits 0 after a failed script unless told otherwise
        import traceback

        traceback.print_exc()
        print(f"render.py: error: {e}", file=sys.stderr)
        sys.exit(1)
