"""What parvo renders stays bit for bit the same: across optimisations and thread counts."""

import numba
import numpy as np
import pytest

from images import REFERENCE, render_all


@pytest.fixture(scope="module")
def rendered():
    return render_all()


def test_images_match_the_stored_references(rendered):
    ref = np.load(REFERENCE)
    assert sorted(ref.files) == sorted(rendered)
    for name, image in rendered.items():
        assert np.array_equal(ref[name], image), (
            f"{name}: {np.count_nonzero(ref[name] != image)} values differ from "
            "tests/data/reference_images.npz"
        )


def test_one_thread_gives_the_same_images_as_all(rendered):
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        single = render_all()
    finally:
        numba.set_num_threads(before)
    for name, image in rendered.items():
        assert np.array_equal(single[name], image), name
