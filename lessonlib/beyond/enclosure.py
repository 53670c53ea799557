r"""A characteristic root of eq. (7) enclosed with interval arithmetic: a proof of instability.

``f(s) = det(s I - A0 - sum_k A_k e^{-s tau_k})`` is enclosed with ``mpmath.iv`` (every result
contains the exact value; ``A0, A_k`` from :func:`lessonlib.exact.relative_system`) on boxes
covering the boundary of a small square. A box whose enclosure misses 0 maps into an open
half-plane, so along it ``f`` changes quadrant at most once net: the quadrant changes add up
to the winding number, i.e. (argument principle) the number of roots in the square.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from mpmath import iv
from numpy.typing import ArrayLike

from .. import exact
from .._format import cnum, num
from .._validate import finite_scalar, integer, per_edge
from ..dde import LinearDDE
from ..verdict import Verdict
from .roots import _dde

#: Bits of the interval arithmetic (double-double: rounding stays far below a 1e-8 square).
PRECISION = 106


def _interval_system(system: Any) -> list[list[list]]:
    """``A0`` and the ``A_k`` of eq. (7), exact rationals, as enclosing interval matrices."""
    A0, Ak = (system.A0, system.Ak) if isinstance(system, LinearDDE) else \
        exact.relative_system(system)
    return [[[iv.mpf(x.numerator) / x.denominator for x in row] for row in exact._rational(M)]
            for M in (A0, *Ak)]


def _det(M: list[list]) -> Any:
    """Return the determinant by expansion in minors, each minor once (``d 2^d`` products)."""
    d = len(M)

    @cache
    def minor(cols: tuple[int, ...]) -> Any:  # rows d - len(cols).., these columns
        if not cols:
            return iv.mpf(1)
        row, total = M[d - len(cols)], iv.mpf(0)
        for i, c in enumerate(cols):
            term = row[c] * minor(cols[:i] + cols[i + 1:])
            total = total + term if i % 2 == 0 else total - term
        return total

    return minor(tuple(range(d)))


def _f(data: list[list[list]], tau: list, s: Any) -> Any:
    """Return an enclosure of ``det(s I - A0 - sum_k A_k e^{-s tau_k})`` over the box ``s``."""
    A0, *Ak = data
    e = [iv.exp(-s * t) for t in tau]
    d = len(A0)
    return _det([[(s if i == j else 0) - A0[i][j] - sum(A[i][j] * ek for A, ek in zip(
        Ak, e, strict=True)) for j in range(d)] for i in range(d)])


def _quadrant(z: Any) -> int | None:
    """0..3 for ``arg z`` in ``[0, pi/2)``, ``[pi/2, pi)``, ...; None: undecided."""
    re, im = (1 if x > 0 else -1 if x < 0 else 0 if x == 0 else None for x in (z.real, z.imag))
    if re is None or im is None or re == im == 0:
        return None
    return 0 if re > 0 <= im else 1 if im > 0 else 2 if re < 0 else 3


def _winding(data: list[list[list]], tau: list, corners: list[complex], pieces: int,
             max_boxes: int) -> tuple[int | None, int]:
    """Winding number of ``f`` along the closed polygon ``corners``, each side in ``pieces``."""
    sides = zip(corners, corners[1:] + corners[:1], strict=True)
    points = [a + (b - a) * i / pieces for a, b in sides for i in range(pieces)]  # i = 0: a
    todo, turns, boxes = list(zip(points, points[1:] + points[:1], strict=True)), 0, 0
    quadrant = cache(lambda z: _quadrant(_f(data, tau, iv.mpc(z.real, z.imag))))
    while todo:
        a, b = todo.pop()
        if (boxes := boxes + 1) > max_boxes:
            return None, boxes
        side = iv.mpc(iv.mpf([min(a.real, b.real), max(a.real, b.real)]),
                      iv.mpf([min(a.imag, b.imag), max(a.imag, b.imag)]))
        image = _f(data, tau, side)  # contains f on the segment [a, b]
        if 0 in image.real and 0 in image.imag:  # may contain 0: cut the segment in two
            todo += [(a, (a + b) / 2), ((a + b) / 2, b)]
            continue
        qa, qb = quadrant(a), quadrant(b)
        if qa is None or qb is None or (qb - qa) % 4 == 2:  # the latter cannot happen
            return None, boxes
        turns += (qb - qa + 1) % 4 - 1  # the image lies in a half-plane: -1, 0 or +1
    return (turns // 4 if turns % 4 == 0 else None), boxes


def enclose_root(system: Any, tau: ArrayLike, guess: complex, radius: float | None = None,
                 max_boxes: int = 4000) -> Verdict:
    r"""Prove how many roots of eq. (7) lie in the square of half-side ``radius`` around ``guess``.

    ``system``: a MultiAgentSystem, Example or LinearDDE; ``tau``: one constant delay per edge
    (or delay term); ``guess``: e.g. a root of :func:`lessonlib.beyond.roots.rightmost_roots`;
    ``radius``: by default ``1e-8 max(1, |guess|)``. Boundary boxes are cut in two until
    ``f``'s enclosure (:data:`PRECISION` bits) misses 0, at most ``max_boxes``. The verdict
    holds when exactly one root is inside; ``evidence``: ``winding`` (the number of roots,
    None: undecided), ``right_half_plane`` (``Re s > 0`` on the whole square) and
    ``unstable`` (both: no consensus at these delays, whatever the rounding), ``centre``,
    ``radius``, ``boxes``. About 0.2 s for lesson 06's two corners (``benchmarks/exact.py``).

    Examples
    --------
    ``x'(t) = x(t) - 2 x(t - 1)``: its roots are ``1 + W_k(-2/e)`` (Lambert W).

    >>> from lessonlib.dde import LinearDDE
    >>> from scipy.special import lambertw
    >>> root = complex(1 + lambertw(-2 / np.e))  # 0.469 + 1.133j
    >>> enc = enclose_root(LinearDDE([[1.0]], [[[-2.0]]]), 1.0, root)
    >>> bool(enc), enc.evidence["unstable"], enc.evidence["radius"] < 2e-8
    (True, True, True)
    """
    system = _dde(system)
    taus = per_edge("tau", tau, system.r)
    try:
        guess = complex(guess)
    except (TypeError, ValueError):
        raise ValueError(f"guess must be a finite complex number; got {guess!r}") from None
    if not np.isfinite(guess):
        raise ValueError(f"guess must be a finite complex number; got {guess}")
    h = 1e-8 * max(1.0, abs(guess)) if radius is None else finite_scalar("radius", radius, 0.0)
    max_boxes = integer("max_boxes", max_boxes, minimum=1)
    old = iv.prec
    try:
        iv.prec = PRECISION
        data = _interval_system(system)
        tau_iv = [iv.mpf(float(t)) for t in taus]
        corners = [guess + h * c for c in (1 - 1j, 1 + 1j, -1 + 1j, -1 - 1j)]  # floats
        winding, boxes = _winding(data, tau_iv, corners, 8, max_boxes)
    finally:
        iv.prec = old
    reach = max(max(abs(c.real - guess.real), abs(c.imag - guess.imag)) for c in corners)
    radius = reach * (1 + 1e-15) + 1e-15 * abs(guess)  # every point in the square
    right = min(c.real for c in corners) > 0
    where = f"the square of half-side {num(radius, 3)} centred at {cnum(guess, 10)}"
    status, sentence = ("undecided", f"within {boxes} boxes f's enclosures on the boundary "
                        f"of {where} did not all exclude 0") if winding is None else (
        "one root enclosed" if winding == 1 else f"{winding} roots", f"det Delta(s) winds "
        f"{'once' if winding == 1 else f'{winding} times'} around 0 along the boundary of "
        f"{where} ({boxes} boxes): {winding} root{'s' * (winding != 1)} inside")
    if winding and right:
        sentence += "; Re s > 0 on all of it: no consensus at these delays"
    return Verdict(status, None if winding is None else winding == 1, sentence, {
        "winding": winding, "right_half_plane": right, "unstable": bool(winding) and right,
        "centre": guess, "radius": radius, "boxes": boxes}, subject="root enclosure")
