"""Helpers for the Mesa conformance tests: the oracle's availability and the comparison metric.

Mesa's llvmpipe is the reference. Two GL drivers do not agree exactly either, so the tolerance
of a case is how far softpipe is from llvmpipe on it (``DESIGN.md``): parvo passes when it is at
least as close to llvmpipe as softpipe is, on both figures of :class:`Distance`.

    from conformance import require_mesa, compare, assert_as_close_as_softpipe

    @pytest.fixture(scope="module")
    def gl():
        return require_mesa()

    def test_case(gl):
        res = gl.render_both(W, H, ...)
        agreement = compare(parvo_rgba, res["llvmpipe"]["color"], res["softpipe"]["color"])
        assert_as_close_as_softpipe(agreement, "case name")

Images are (H, W, 4) uint8 (or (H, W, C)), top row first, as ``Framebuffer.to_array()`` and
``parvo.mesa.render`` return them.
"""

import os
from dataclasses import dataclass

import numpy as np
import pytest

from parvo import mesa

__all__ = [
    "WITHIN",
    "MEAN_SLACK",
    "Distance",
    "Agreement",
    "require_mesa",
    "compare",
    "assert_as_close_as_softpipe",
    "assert_equal_to_llvmpipe",
]

#: A pixel agrees when its largest channel difference is at most this many 8-bit units.
WITHIN = 8
#: Float noise allowed on the mean error (0..255 units) beyond softpipe's.
MEAN_SLACK = 0.02
#: How many of the most different pixels a failure message lists.
_SHOW = 6


def require_mesa():
    """Return :mod:`parvo.mesa` if llvmpipe and softpipe both work, else skip the test.

    With ``PARVO_REQUIRE_MESA=1`` in the environment a missing oracle fails the test instead,
    so CI cannot pass by skipping. Call it from a (module-scoped) fixture.
    """
    reason = mesa.why_unavailable()
    if reason is not None:
        if os.environ.get("PARVO_REQUIRE_MESA") == "1":
            pytest.fail(f"PARVO_REQUIRE_MESA=1 but Mesa is unavailable: {reason}")
        pytest.skip(f"Mesa EGL oracle unavailable: {reason}")
    return mesa


@dataclass(frozen=True)
class Distance:
    """How far one image is from llvmpipe's.

    share_within_8 : fraction of pixels whose largest channel difference is <= 8 (of 255)
    mean_error : mean absolute difference over all pixels and channels, in 0..255 units
    max_error : the largest channel difference anywhere
    """

    share_within_8: float
    mean_error: float
    max_error: int

    def __str__(self):
        return (f"{100 * self.share_within_8:.2f}% within {WITHIN}, mean {self.mean_error:.3f}, "
                f"max {self.max_error}")


@dataclass(frozen=True, eq=False)
class Agreement:
    """parvo's and softpipe's distances from llvmpipe on one case, and the three images."""

    parvo: Distance
    softpipe: Distance
    pixels: int
    parvo_image: np.ndarray
    llvmpipe_image: np.ndarray
    softpipe_image: np.ndarray

    @property
    def exact(self):
        """parvo's image equals llvmpipe's."""
        return self.parvo.max_error == 0

    def worst_pixels(self, n=_SHOW):
        """The n pixels where parvo differs most from llvmpipe, as readable lines."""
        return _worst(self.parvo_image, self.llvmpipe_image, self.softpipe_image, n)


def _as_image(name, img):
    a = np.asarray(img)
    if a.ndim == 2:
        a = a[..., None]
    if a.ndim != 3:
        raise ValueError(f"{name} must be an (H, W, C) image, got shape {a.shape}")
    return a.astype(np.int32)


def _distance(img, ref):
    diff = np.abs(img - ref)
    per_pixel = diff.max(axis=-1)
    return Distance(
        share_within_8=float((per_pixel <= WITHIN).mean()),
        mean_error=float(diff.mean()),
        max_error=int(per_pixel.max()),
    )


def compare(parvo_rgba, llvmpipe_rgba, softpipe_rgba):
    """The :class:`Agreement` of parvo's and softpipe's images with llvmpipe's (all 8-bit)."""
    p = _as_image("parvo_rgba", parvo_rgba)
    ll = _as_image("llvmpipe_rgba", llvmpipe_rgba)
    sp = _as_image("softpipe_rgba", softpipe_rgba)
    if not p.shape == ll.shape == sp.shape:
        raise ValueError(f"image shapes differ: parvo {p.shape}, llvmpipe {ll.shape}, "
                         f"softpipe {sp.shape}")
    return Agreement(
        parvo=_distance(p, ll),
        softpipe=_distance(sp, ll),
        pixels=p.shape[0] * p.shape[1],
        parvo_image=p,
        llvmpipe_image=ll,
        softpipe_image=sp,
    )


def _worst(p, ll, sp, n):
    per_pixel = np.abs(p - ll).max(axis=-1)
    order = np.argsort(per_pixel, axis=None, kind="stable")[::-1][:n]
    lines = []
    for flat in order:
        row, col = np.unravel_index(flat, per_pixel.shape)
        if per_pixel[row, col] == 0:
            break
        lines.append(f"  (row {row}, col {col}) top-first: parvo {p[row, col].tolist()} "
                     f"llvmpipe {ll[row, col].tolist()} softpipe {sp[row, col].tolist()}")
    return lines


def assert_as_close_as_softpipe(agreement, case_name):
    """Fail unless parvo is at least as close to llvmpipe as softpipe is, on both figures.

    Slack for float noise only: one pixel on the share, :data:`MEAN_SLACK` on the mean error.
    """
    a = agreement
    share_ok = a.parvo.share_within_8 >= a.softpipe.share_within_8 - 1.0 / a.pixels
    mean_ok = a.parvo.mean_error <= a.softpipe.mean_error + MEAN_SLACK
    if share_ok and mean_ok:
        return
    failed = [what for what, ok in (("share within 8", share_ok), ("mean error", mean_ok))
              if not ok]
    lines = [
        f"{case_name}: parvo is farther from llvmpipe than softpipe is ({', '.join(failed)})",
        f"  parvo    vs llvmpipe: {a.parvo}",
        f"  softpipe vs llvmpipe: {a.softpipe}",
        f"  ({a.pixels} pixels; most different from llvmpipe:)",
        *a.worst_pixels(),
    ]
    pytest.fail("\n".join(lines), pytrace=False)


def assert_equal_to_llvmpipe(agreement, case_name):
    """Fail unless parvo's image equals llvmpipe's exactly (cases with an exact expectation)."""
    a = agreement
    if a.exact:
        return
    count = int((np.abs(a.parvo_image - a.llvmpipe_image).max(axis=-1) > 0).sum())
    lines = [
        f"{case_name}: parvo differs from llvmpipe on {count} of {a.pixels} pixels "
        "(exact expected)",
        f"  parvo    vs llvmpipe: {a.parvo}",
        f"  softpipe vs llvmpipe: {a.softpipe}",
        *a.worst_pixels(),
    ]
    pytest.fail("\n".join(lines), pytrace=False)
