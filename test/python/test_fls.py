"""auvsil.fls: FLS_IMAGE to RGB. The fan drawn from a png-polar message (the repo's default)
matches the sonar's own picture of the same ping (a picture message), and bad messages
are refused clearly."""

from __future__ import annotations

import io
import subprocess

import lcm
import numpy as np
import pytest
import yaml
from auvsil import fls, logs
from conftest import BUILD, REPO
from PIL import Image, PngImagePlugin

RUGGED = REPO / "config" / "scenarios" / "rugged_terrain.yaml"


def images(tmp_path, label, sonar_block=None) -> list:
    doc = yaml.safe_load(RUGGED.read_text())
    doc["terrain"]["bottom"] = str(RUGGED.parent / doc["terrain"]["bottom"])
    if sonar_block:
        doc["sonar"] = sonar_block
    scen, log = tmp_path / f"{label}.yaml", tmp_path / f"{label}.lcmlog"
    scen.write_text(yaml.safe_dump(doc))
    subprocess.run([str(BUILD / "bin" / "auvsil_host"), "--scenario", str(scen), "--log",
                    str(log), "--max-time-s", "30"], check=True, capture_output=True, timeout=300)
    decode = logs.lcm_type("sonar_image_t").decode
    return [decode(e.data) for e in lcm.EventLog(str(log), "r") if e.channel == "FLS_IMAGE"]


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fls")
    return images(tmp, "polar"), images(tmp, "picture", {"image": {"message": "picture"}})


def test_polar_fan_matches_the_sonars_picture(both):
    polar, picture = both
    assert len(polar) == len(picture) >= 140
    assert {m.encoding for m in polar} == {"png-polar"}
    assert {m.encoding for m in picture} == {"png"}
    assert sum(m.n_bytes for m in polar) * 4 < sum(m.n_bytes for m in picture)
    for mp, mc in list(zip(polar, picture, strict=True))[::30]:
        assert mp.utime == mc.utime
        im = Image.open(io.BytesIO(bytes(mp.data)))
        got = fls.fan_indices(mp, np.asarray(im)[::-1], float(im.info["fan_axis_deg"]))
        want = np.asarray(Image.open(io.BytesIO(bytes(mc.data))))
        assert got.shape == want.shape == (mc.height_px, mc.width_px)
        echo = (got > 0) & (got < 255) & (want > 0) & (want < 255)
        assert echo.sum() > 50_000
        d = np.abs(got[echo].astype(int) - want[echo].astype(int))
        # the sonar's remap weights are fixed point (1/32 px): at most 2 levels of 253 apart
        assert d.max() <= 2 and (d == 0).mean() > 0.7
        assert ((got > 0) != (want > 0)).mean() < 0.01  # the fan's outline
        assert ((got == 255) != (want == 255)).mean() < 0.02  # rings, edges, labels
        rgb, rgb_want = fls.picture(mp), fls.picture(mc)
        assert rgb.shape == rgb_want.shape == (mc.height_px, mc.width_px, 3)
        assert rgb.dtype == np.uint8
        assert np.abs(rgb.astype(int) - rgb_want.astype(int))[echo].max() <= 12


def test_refuses_what_it_cannot_draw(both):
    m = both[0][0]
    m.encoding = "jpeg"
    assert fls.picture(m) is None
    m.encoding, m.data, m.n_bytes = "png-polar", b"", 0
    assert fls.picture(m) is None
    buf = io.BytesIO()
    Image.new("P", (10, 10)).save(buf, format="PNG")
    m.data = buf.getvalue()
    m.n_bytes = len(m.data)
    with pytest.raises(ValueError, match="10 x 10 px, the message says 45 beams x 256 bins"):
        fls.picture(m)
    buf = io.BytesIO()
    Image.new("RGB", (45, 256)).save(buf, format="PNG")
    m.data = buf.getvalue()
    m.n_bytes = len(m.data)
    with pytest.raises(ValueError, match="a palette PNG expected"):
        fls.picture(m)


def _image_message(pixels: np.ndarray, compress_level: int, text="0.0") -> bytes:
    im = Image.fromarray(pixels, mode="P")
    im.putpalette([v for i in range(256) for v in (i, 255 - i, i // 2)])
    buf = io.BytesIO()
    info = PngImagePlugin.PngInfo()
    info.add_text("fan_axis_deg", text)
    im.save(buf, "PNG", compress_level=compress_level, pnginfo=info)
    m = logs.lcm_type("sonar_image_t")()
    m.utime, m.n_beams, m.n_range_bins, m.encoding = 200000, 45, 256, "png-polar"
    m.data = buf.getvalue()
    m.n_bytes = len(m.data)
    return m.encode()


def test_canonical_image_equal_for_the_same_pixels_under_another_deflate_stream():
    rng = np.random.default_rng(4)
    px = rng.integers(1, 255, (256, 45), dtype=np.uint8)
    a, b = _image_message(px, 1), _image_message(px, 9)
    assert a != b  # two deflate streams of the same picture
    assert fls.canonical(a) == fls.canonical(b)
    other = px.copy()
    other[100, 20] ^= 1  # one echo level off
    assert fls.canonical(_image_message(other, 1)) != fls.canonical(a)
    assert fls.canonical(_image_message(px, 1, text="5.0")) != fls.canonical(a)  # the text too
    # Everything but the PNG is still compared byte for byte.
    msg = logs.lcm_type("sonar_image_t").decode(a)
    msg.utime += 1
    assert fls.canonical(msg.encode()) != fls.canonical(a)
    assert fls.canonical(b"not a message") == b"not a message"
