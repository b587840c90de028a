"""Every lesson in examples/ runs and writes its PNG."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("[0-9]*.py"))


def test_there_are_lessons():
    assert len(EXAMPLES) >= 4


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_runs(script, tmp_path):
    r = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    png = tmp_path / f"{script.stem}.png"
    img = np.asarray(Image.open(png).convert("RGB")).astype(int)
    # Something was drawn: the image is not one flat colour.
    assert img.reshape(-1, 3).std(axis=0).max() > 10
