"""Turn FLS fan images into an animated GIF (or an MP4 when ffmpeg is installed).

Sources: a folder of PNG frames (``auvsil_sonar --fls-frames DIR`` writes
``fls_<utime>.png``; frames are taken in name order) or an LCM log with the
``FLS_IMAGE`` channel (``sonar_image_t``, ``png`` pictures or ``png-polar`` echo levels
drawn as the fan by ``auvsil.fls``).

    python -m auvsil.fls_video runs/x/run.lcmlog -o fls.gif [--fps 5] [--every 2]
    python -m auvsil.fls_video frames/ -o fls.gif
    python -m auvsil.fls_video runs/x/run.lcmlog -o fls.mp4     # needs ffmpeg

The frame rate defaults to the images' own rate (5 Hz); ``--speed`` plays faster.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from PIL import Image

from . import fls


def frames_from_folder(folder) -> list[Image.Image]:
    files = sorted(Path(folder).glob("*.png"))
    if not files:
        raise ValueError(f"{folder}: no .png frames")
    return [Image.open(f).convert("RGB") for f in files]


def frames_from_log(path, channel: str = "FLS_IMAGE") -> tuple[list[Image.Image], list[float]]:
    from .logs import read_log

    log = read_log(path, channels=[channel])
    if channel not in log or log.count(channel) == 0:
        raise ValueError(f"{path}: no {channel} messages")
    ch = log[channel]
    frames, times = [], []
    for i in range(len(ch)):
        rgb = fls.picture(ch.message(i))
        if rgb is None:
            continue
        frames.append(Image.fromarray(rgb))
        times.append(ch.message(i).utime * 1e-6)
    if not frames:
        raise ValueError(f"{path}: {channel} holds no PNG images")
    return frames, times


def write_video(frames: list[Image.Image], out, fps: float = 5.0) -> Path:
    """Writes a GIF (Pillow) or, for .mp4/.webm, pipes PNGs to ffmpeg."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    if not frames:
        raise ValueError("no frames")
    if not fps > 0:
        raise ValueError("fps must be > 0")
    if out.suffix.lower() == ".gif":
        # Palette per frame, no dithering: the sonar colormap already is 8-bit.
        pal = [
            f.convert("P", palette=Image.Palette.ADAPTIVE, colors=255, dither=Image.Dither.NONE)
            for f in frames
        ]
        pal[0].save(
            out,
            save_all=True,
            append_images=pal[1:],
            duration=max(20, int(round(1000.0 / fps))),
            loop=0,
            optimize=False,
        )
        return out
    ffmpeg = shutil.which("ffmpeg")
    if ffmpeg is None:
        raise RuntimeError("ffmpeg not found: write a .gif instead")
    with tempfile.TemporaryDirectory() as tmp:
        for k, f in enumerate(frames):
            f.save(Path(tmp) / f"f_{k:06d}.png")
        subprocess.run(
            [
                ffmpeg,
                "-y",
                "-loglevel",
                "error",
                "-framerate",
                f"{fps:g}",
                "-i",
                str(Path(tmp) / "f_%06d.png"),
                "-pix_fmt",
                "yuv420p",
                "-vf",
                "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                str(out),
            ],
            check=True,
        )
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m auvsil.fls_video", description=__doc__.split("\n")[0]
    )
    p.add_argument("source", help="a folder of PNG frames or an LCM log with FLS_IMAGE")
    p.add_argument("-o", "--out", required=True, help="output .gif (or .mp4 with ffmpeg)")
    p.add_argument(
        "--fps", type=float, default=None, help="frames per second (default: the image rate)"
    )
    p.add_argument(
        "--speed", type=float, default=1.0, help="play this many times faster (default 1)"
    )
    p.add_argument("--every", type=int, default=1, help="keep every N-th frame (default 1)")
    p.add_argument("--channel", default="FLS_IMAGE", help="log channel (default FLS_IMAGE)")
    a = p.parse_args(argv)
    try:
        src = Path(a.source)
        if src.is_dir():
            frames, rate = frames_from_folder(src), 5.0
        else:
            frames, times = frames_from_log(src, a.channel)
            rate = (
                (len(times) - 1) / (times[-1] - times[0])
                if len(times) > 1 and times[-1] > times[0]
                else 5.0
            )
        if a.every < 1 or a.speed <= 0:
            raise ValueError("--every must be >= 1 and --speed > 0")
        frames = frames[:: a.every]
        fps = (a.fps if a.fps else rate / a.every) * a.speed
        out = write_video(frames, a.out, fps)
    except (ValueError, RuntimeError, OSError) as e:
        print(f"fls_video: {e}", file=sys.stderr)
        return 2
    print(f"{out}: {len(frames)} frames at {fps:g} fps")
    return 0


if __name__ == "__main__":
    sys.exit(main())
