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
    frames = _legend_frames(demo, full.shape[:2])
    buf = io.BytesIO()
    demo.figure.savefig(buf, format="png", dpi=demo.png_dpi)
    saved = _pixels(buf.getvalue())
    assert saved.shape == full.shape
    off = np.abs(saved - full).max(axis=2) > 0
    assert not (off & ~frames).any(), \
        f"{int((off & ~frames).sum())} pixels away from a legend's frame differ from savefig"
    demo.picture.png()  # savefig marks the figure stale: draw it again, then forget
    demo.picture.full_draws, demo.picture.quick_draws = counts  # this check's own draws


def _legend_frames(demo, shape: tuple[int, int]) -> np.ndarray:
    """Mask of the pixels within 2.5 px of an opaque legend's frame line."""
    rows, cols = np.mgrid[0:shape[0], 0:shape[1]]
    x, y = cols + 0.5, shape[0] - rows - 0.5  # pixel centres in display coordinates
    mask = np.zeros(shape, dtype=bool)
    renderer = demo.picture.canvas.get_renderer()
    for ax in demo.figure.axes:
        legend = ax.get_legend()
        if legend is None:
            continue
        box = legend.get_window_extent(renderer)
        near_x = (x >= box.x0 - 2.5) & (x <= box.x1 + 2.5)
        near_y = (y >= box.y0 - 2.5) & (y <= box.y1 + 2.5)
        inside = (x > box.x0 + 2.5) & (x < box.x1 - 2.5) & (y > box.y0 + 2.5) & \
            (y < box.y1 - 2.5)
        mask |= near_x & near_y & ~inside
    return mask


@pytest.fixture
def same_as_full_draw():
    """The check :func:`picture_is_a_full_draw`."""
    return picture_is_a_full_draw
