"""Shared checks of the demos' pictures."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image


def _pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def picture_is_a_full_draw(demo) -> None:
    """Assert that the picture a demo shows is what a full matplotlib draw gives.

    The PNG in the page after a move (drawn by redrawing only the moving artists over a
    saved background) must be pixel for pixel the PNG of a full draw of the same figure in
    the same state, and that must be matplotlib's own ``savefig`` up to the antialiased
    pixels next to an opaque legend's frame (which is pasted back, not drawn again). The
    check's own draws are not counted in the demo's ``picture.full_draws``.
    """
    counts = demo.picture.full_draws, demo.picture.quick_draws
    shown = _pixels(bytes(demo.image.value))
    demo.picture.invalidate()
    full = _pixels(demo.picture.png())
    assert shown.shape == full.shape
    differ = np.abs(shown - full).max(axis=2) > 0
    assert not differ.any(), f"{int(differ.sum())} pixels differ from a full draw"
    buf = io.BytesIO()
    demo.figure.savefig(buf, format="png", dpi=demo.png_dpi)
    saved = _pixels(buf.getvalue())
    assert saved.shape == full.shape
    off = np.abs(saved - full).max(axis=2)
    assert (off > 0).mean() < 2e-3 and (off > 64).sum() == 0, \
        f"{int((off > 0).sum())} pixels differ from savefig, by up to {off.max()}"
    demo.picture.png()  # savefig marks the figure stale: draw it again, then forget
    demo.picture.full_draws, demo.picture.quick_draws = counts  # this check's own draws


@pytest.fixture
def same_as_full_draw():
    """The check :func:`picture_is_a_full_draw`."""
    return picture_is_a_full_draw
