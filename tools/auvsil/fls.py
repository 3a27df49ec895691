"""FLS_IMAGE messages (``sonar_image_t``) to RGB pictures, for the report, the live view and
``auvsil.fls_video``.

Two encodings (``image.message`` in config/sensors/sonar.yaml):

* ``png``: the Cartesian fan picture itself, ``width_px`` x ``height_px``;
* ``png-polar``: the echo levels, a palette PNG of ``n_beams`` columns (left to right) by
  ``n_range_bins`` rows (top row = farthest bin). :func:`picture` draws the fan from them
  as the sonar does for ``png``: the apex at (``apex_x_px``, ``apex_y_px``), ``metres_per_px``,
  bilinear between bin and beam centres, index 0 (black) outside the fan, range rings, the
  fan's edges and their angles (the PNG's ``fan_axis_deg`` text: the fan's axis) in the
  overlay colour (palette index 255).

    from auvsil import fls
    rgb = fls.picture(msg)        # (height, width, 3) uint8, or None (no or unknown data)
"""

from __future__ import annotations

import functools
import io

import numpy as np
from PIL import Image, ImageDraw

OVERLAY = 255  # palette index of the overlay ink (0: outside the fan, 1..254 echo levels)


@functools.lru_cache(maxsize=8)
def _fan_geometry(w: int, h: int, mpp: float, ax: float, ay: float, rmin: float, rmax: float,
                  fov: float, nb: int, nr: int, vertical: bool, axis_deg: float):
    """Source coordinates into the zero-bordered polar levels for every pixel, and the
    overlay mask: the same mapping as the sonar's remap (sensors/src/fls_image.cpp)."""
    half = 0.5 * fov
    bin_m = (rmax - rmin) / nr
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float64)
    dx, dy = (xx - ax) * mpp, (ay - yy) * mpp
    r, phi = np.hypot(dx, dy), np.arctan2(dx, dy)
    inside = (r >= rmin) & (r <= rmax) & (np.abs(phi) <= half)
    mx = np.where(inside, (phi + half) / fov * nb + 0.5, 0.0)
    my = np.where(inside, (r - rmin) / bin_m + 0.5, 0.0)
    x0, y0 = np.floor(mx).astype(np.int64), np.floor(my).astype(np.int64)
    fx, fy = mx - x0, my - y0
    x0, y0 = np.clip(x0, 0, nb), np.clip(y0, 0, nr)
    # overlay: rings, fan edges and centre line, labels (drawn once per geometry)
    ink = Image.new("L", (w, h), 0)
    d = ImageDraw.Draw(ink)
    apex = (round(ax), round(ay))
    ring_step = 20.0 if rmax > 60.0 else 10.0
    deg = 180.0 / np.pi
    rr = ring_step
    while rr <= rmax + 1e-9:
        rp = round(rr / mpp)
        d.arc([apex[0] - rp, apex[1] - rp, apex[0] + rp, apex[1] + rp],
              -90.0 - half * deg, -90.0 + half * deg, fill=1)
        d.text((apex[0] + 3, apex[1] - rp + 2), f"{rr:.0f} m", fill=1)
        rr += ring_step
    for k in (-1, 0, 1):
        p = k * half
        end = (apex[0] + round(rmax / mpp * np.sin(p)), apex[1] - round(rmax / mpp * np.cos(p)))
        d.line([apex, end], fill=1)
        label = f"{axis_deg + p * deg:+.1f}"
        d.text((min(max(end[0] - 12, 1), w - 30), max(2, end[1] - 14)), label, fill=1)
    d.text((4, h - 20), "FLS vertical (elev deg)" if vertical else "FLS horizontal (brg deg)",
           fill=1)
    overlay = np.asarray(ink, dtype=bool)
    return inside, x0, y0, fx, fy, overlay


def fan_indices(msg, levels: np.ndarray, axis_deg: float = 0.0) -> np.ndarray:
    """The fan picture's palette indices from the polar levels (rows = range bins, row 0 =
    nearest; columns = beams); axis_deg labels the fan's edges (its axis: elevation of a
    vertical FLS, bearing of a horizontal one)."""
    nr, nb = levels.shape
    inside, x0, y0, fx, fy, overlay = _fan_geometry(
        int(msg.width_px), int(msg.height_px), float(msg.metres_per_px), float(msg.apex_x_px),
        float(msg.apex_y_px), float(msg.min_range_m), float(msg.max_range_m),
        float(msg.fov_rad), nb, nr, int(msg.fls_configuration) == 0, float(axis_deg))
    src = np.zeros((nr + 2, nb + 2), np.float64)  # one-sample zero border, as in the sonar
    src[1:-1, 1:-1] = levels
    v = ((1 - fy) * ((1 - fx) * src[y0, x0] + fx * src[y0, x0 + 1])
         + fy * ((1 - fx) * src[y0 + 1, x0] + fx * src[y0 + 1, x0 + 1]))
    idx = np.where(inside, np.clip(np.rint(v), 0, 254), 0).astype(np.uint8)
    idx[overlay] = OVERLAY
    return idx


def picture(msg) -> np.ndarray | None:
    """The message's fan picture as (height, width, 3) uint8 RGB; None without data or for
    an encoding other than png and png-polar."""
    enc = str(msg.encoding).lower()
    data = bytes(msg.data)
    if not data or enc not in ("png", "png-polar"):
        return None
    im = Image.open(io.BytesIO(data))
    if enc == "png":
        return np.asarray(im.convert("RGB"))
    if im.mode != "P":
        raise ValueError(f"FLS_IMAGE png-polar: a palette PNG expected, got mode {im.mode}")
    if im.size != (int(msg.n_beams), int(msg.n_range_bins)):
        raise ValueError(f"FLS_IMAGE png-polar: {im.size[0]} x {im.size[1]} px, the message "
                         f"says {msg.n_beams} beams x {msg.n_range_bins} bins")
    levels = np.asarray(im)[::-1]  # top row farthest -> row 0 nearest
    pal = np.array(im.getpalette()[:768], np.uint8).reshape(-1, 3)
    if len(pal) < 256:
        pal = np.vstack([pal, np.zeros((256 - len(pal), 3), np.uint8)])
    try:
        axis_deg = float(im.info.get("fan_axis_deg", 0.0))
    except ValueError:
        axis_deg = 0.0
    return pal[fan_indices(msg, levels, axis_deg)]


def canonical(data: bytes) -> bytes:
    """An encoded ``sonar_image_t`` with its PNG replaced by what the PNG holds (size, mode,
    text chunks, palette, pixels): equal for two messages that show the same picture.

    The determinism tests and ``auvsil.replay compare`` compare FLS_IMAGE this way. The
    sonar's deflate (ISA-L) has once been seen to write a different, equally valid stream for
    the same pixels inside a run (docs/design.md, "Determinism rule"); every other field and
    channel is compared byte for byte. Bytes that are not a decodable message are returned
    unchanged (so they still compare byte for byte)."""
    from .logs import lcm_type

    try:
        msg = lcm_type("sonar_image_t").decode(data)
        im = Image.open(io.BytesIO(bytes(msg.data)))
        im.load()
    except Exception:  # noqa: BLE001 - not an image message: compare the bytes
        return data
    content = repr((im.size, im.mode, sorted(im.info.items()), im.getpalette())).encode()
    msg.data = content + im.tobytes()
    msg.n_bytes = len(msg.data)
    return msg.encode()
