"""The parvo command: the demo renders, mistakes print one line and exit 2."""

import subprocess
import sys

import numpy as np
from PIL import Image

from parvo.cli import main


def test_demo_writes_the_scene(tmp_path):
    out = tmp_path / "demo.png"
    assert main(["demo", "-o", str(out), "--size", "160x120"]) == 0
    img = np.asarray(Image.open(out))
    assert img.shape == (120, 160, 4)
    img = img.astype(int)
    # Sky at the top, the floor at the bottom; the red Gouraud and Phong spheres side by side
    # left of the centre, the blue toon teapot on the right.
    sky, floor = img[2, 80, :3], img[-2, 10, :3]
    assert sky[2] > sky[0] and sky[2] > 150
    assert abs(floor[0] - floor[2]) < 40
    for red in (img[65, 32, :3], img[65, 75, :3]):
        assert red[0] > 2 * red[1] and red[0] > 100
    teapot = img[63, 122, :3]
    assert teapot[2] > teapot[0] + 100
    assert not list(tmp_path.glob("*.part"))


def _run(*args):
    return subprocess.run([sys.executable, "-m", "parvo.cli", *args], capture_output=True,
                          text=True, timeout=120)


def test_bad_size_is_one_line_not_a_traceback():
    r = _run("demo", "--size", "0x10")
    assert r.returncode == 2
    assert "width and height must be 1 to 16384" in r.stderr
    assert "Traceback" not in r.stderr


def test_missing_folder_and_wrong_suffix(tmp_path):
    r = _run("demo", "-o", str(tmp_path / "nowhere" / "demo.png"))
    assert r.returncode == 2 and "does not exist" in r.stderr and "Traceback" not in r.stderr
    r = _run("demo", "-o", str(tmp_path / "demo.jpg"))
    assert r.returncode == 2 and ".png" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "demo.jpg").exists()


def test_no_command_prints_help():
    r = _run()
    assert r.returncode == 2 and "demo" in r.stdout
