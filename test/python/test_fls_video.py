"""auvsil.fls_video: frames folder or FLS_IMAGE log -> animated GIF."""

import io
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from auvsil import fls_video
from PIL import Image

REPO = Path(__file__).resolve().parents[2]


def _frame(k, w=64, h=48):
    a = np.zeros((h, w, 3), np.uint8)
    a[:, :, 0] = (k * 40) % 256
    a[h // 2, : (k + 1) * 8 % w] = 255
    return Image.fromarray(a)


def test_folder_to_gif(tmp_path):
    frames = tmp_path / "frames"
    frames.mkdir()
    for k in range(5):
        _frame(k).save(frames / f"fls_{k:012d}.png")
    out = tmp_path / "fls.gif"
    assert fls_video.main([str(frames), "-o", str(out), "--fps", "10"]) == 0
    gif = Image.open(out)
    assert gif.n_frames == 5
    assert gif.info["duration"] == 100
    gif.seek(3)
    assert np.asarray(gif.convert("RGB"))[0, 0, 0] == 120  # frame order kept


def test_log_to_gif(tmp_path):
    pytest.importorskip("lcm")
    try:
        from auvsil import sonar_image_t
    except ImportError:
        pytest.skip("LCM Python types not generated")
    from auvsil.logs import write_log

    events = []
    for k in range(4):
        buf = io.BytesIO()
        _frame(k).save(buf, format="PNG")
        m = sonar_image_t()
        m.utime = 200_000 * k
        m.encoding = "png"
        m.data = buf.getvalue()
        m.n_bytes = len(m.data)
        m.width_px, m.height_px, m.n_beams = 64, 48, 45
        events.append(("FLS_IMAGE", m, 1000 + k))
    log = write_log(tmp_path / "run.lcmlog", events)
    out = tmp_path / "fls.gif"
    assert fls_video.main([str(log), "-o", str(out), "--every", "2"]) == 0
    gif = Image.open(out)
    assert gif.n_frames == 2
    assert gif.info["duration"] == 400  # 5 Hz images, every 2nd -> 2.5 fps


def test_errors_are_reported(tmp_path):
    (tmp_path / "empty").mkdir()
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "auvsil.fls_video",
            str(tmp_path / "empty"),
            "-o",
            str(tmp_path / "x.gif"),
        ],
        capture_output=True,
        text=True,
        env={"PYTHONPATH": str(REPO / "tools")},
    )
    assert r.returncode == 2 and "no .png frames" in r.stderr
