r"""Lemmas 2 and 3, the integral inequalities behind Theorem 1, evaluated on functions.

Both bound an integral of ``zdot^T X zdot`` by a quadratic form in a few samples of ``z``;
here both sides are computed for actual functions ``z: R -> R^n`` (Gauss-Legendre), over ``s``
in ``[t - gamma, t]`` (what the paper's integrand ``zdot(t + theta)`` with these limits means).

* Lemma 2 (Jensen, eq. (1)): ``-gamma int_{t-gamma}^t zdot^T X zdot ds <=
  -(z(t) - z(t-gamma))^T X (z(t) - z(t-gamma))`` (Cauchy-Schwarz), an equality exactly when
  ``zdot`` is constant.
* Lemma 3 (the split bound, eq. (2)): for ``h1 <= tau <= h2`` and ``zeta = col(z(t-h1),
  z(t-tau), z(t-h2))``, ``-(h2 - h1) int_{t-h2}^{t-h1} zdot^T Y zdot ds <= zeta^T [[-Y, Y, 0],
  [Y, -2Y, Y], [0, Y, -Y]] zeta``: Lemma 2 on each side of ``t - tau``. The statement prints
  ``+Y`` in the (3, 3) entry (``docs/errata.md`` E7): still true, but useless for Theorem 1
  (``split_matrix(..., printed=True)`` builds it).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
from numpy.typing import ArrayLike

from ._format import num
from ._validate import finite_scalar, integer, real_array

_Curve = Callable[[np.ndarray], np.ndarray]

#: Relative agreement between two quadrature levels at which the integral is accepted.
_QUAD_RTOL = 1e-13


@dataclass(frozen=True, eq=False)
class VectorFunction:
    """A smooth ``z: R -> R^n`` with its derivative; ``z``, ``zdot`` map ``(M,)`` to ``(M, n)``.

    Examples
    --------
    >>> f = VectorFunction("circle", lambda s: np.c_[np.cos(s), np.sin(s)],
    ...                    lambda s: np.c_[-np.sin(s), np.cos(s)], 2)
    >>> f(0.0).tolist(), f(np.zeros(3)).shape
    ([1.0, 0.0], (3, 2))
    """

    name: str
    z: _Curve
    zdot: _Curve
    n: int

    def __call__(self, s: ArrayLike) -> np.ndarray:
        """``z(s)``: shape ``(n,)`` for a number ``s``, ``(M, n)`` for ``M`` of them."""
        return _evaluate(self.z, s, self.n, "z")

    def derivative(self, s: ArrayLike) -> np.ndarray:
        """``zdot(s)``, shaped like :meth:`__call__`."""
        return _evaluate(self.zdot, s, self.n, "zdot")


def _evaluate(fun: _Curve, s: ArrayLike, n: int, name: str) -> np.ndarray:
    s_arr = np.asarray(s, dtype=float)
    flat = np.atleast_1d(s_arr).ravel()
    with np.errstate(over="ignore", invalid="ignore"):
        out = np.asarray(fun(flat), dtype=float)
    if out.shape != (flat.size, n):
        raise ValueError(f"{name}(s) must return shape (len(s), n) = ({flat.size}, {n}); got "
                         f"{out.shape}")
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name}(s) returned NaN or infinity: the interval is too long for "
                         "this function")
    return out[0] if s_arr.ndim == 0 else out


_FAMILIES = ("trigonometric", "polynomial", "damped oscillation", "affine", "constant")


def random_function(family: str = "trigonometric", n: int = 2, seed: int = 0) -> VectorFunction:
    """Return a seeded random smooth function of ``R^n`` from one of five families.

    ``trigonometric``: three random sines and cosines; ``polynomial``: degree 4;
    ``damped oscillation``: like a mode of a delay system; ``affine``: the equality case of
    Lemma 2; ``constant``: every side zero.

    Examples
    --------
    >>> f = random_function("damped oscillation", n=3, seed=2)
    >>> f.name, f(0.5).shape
    ('damped oscillation (seed 2)', (3,))
    """
    if family not in _FAMILIES:
        raise ValueError(f"unknown function family {family!r}; choose one of {list(_FAMILIES)}")
    n = integer("n", n, minimum=1)
    rng = np.random.default_rng(seed)
    c, label = rng.standard_normal(n), f"{family} (seed {seed})"
    if family == "trigonometric":
        w = rng.uniform(0.5, 4.0, 3)
        a, b = rng.standard_normal((2, 3, n)) / w[:, None]    # |zdot| of order 1
        return VectorFunction(label, lambda s: c + np.cos(np.outer(s, w)) @ a
                              + np.sin(np.outer(s, w)) @ b,
                              lambda s: (-np.sin(np.outer(s, w)) * w) @ a
                              + (np.cos(np.outer(s, w)) * w) @ b, n)
    if family == "polynomial":
        coef, fact = rng.standard_normal((5, n)), np.array([1.0, 1.0, 2.0, 6.0, 24.0])
        return VectorFunction(label, lambda s: np.vander(s, 5, increasing=True) / fact @ coef,
                              lambda s: np.vander(s, 4, increasing=True) / fact[:4] @ coef[1:],
                              n)
    if family == "damped oscillation":
        sigma, w = rng.uniform(-1.0, 1.0), rng.uniform(0.5, 4.0)
        a, b = rng.standard_normal((2, n))

        def z(s: np.ndarray) -> np.ndarray:
            return np.exp(sigma * s)[:, None] * (np.outer(np.cos(w * s), a)
                                                 + np.outer(np.sin(w * s), b))

        def zdot(s: np.ndarray) -> np.ndarray:
            return np.exp(sigma * s)[:, None] * (np.outer(np.cos(w * s), sigma * a + w * b)
                                                 + np.outer(np.sin(w * s), sigma * b - w * a))

        return VectorFunction(label, z, zdot, n)
    return affine_function(c, rng.standard_normal(n) if family == "affine" else np.zeros(n),
                           label)


def affine_function(c: ArrayLike, v: ArrayLike, name: str | None = None) -> VectorFunction:
    """Return ``z(s) = c + v s`` (``zdot = v``).

    Examples
    --------
    >>> f = affine_function([1.0, 0.0], [0.5, -1.0])
    >>> f(2.0).tolist(), abs(jensen(f, gamma=2.0).gap) < 1e-12  # Jensen is tight on it
    ([2.0, -2.0], True)
    """
    c_, v_ = real_array("c", c, ndim=1), real_array("v", v, ndim=1)
    if c_.shape != v_.shape:
        raise ValueError(f"c and v must have the same length; got {c_.shape} and {v_.shape}")
    return VectorFunction(name or "affine", lambda s: c_ + np.outer(s, v_),
                          lambda s: np.broadcast_to(v_, (np.size(s), v_.size)), c_.size)


def from_callables(z: Callable[[float], ArrayLike], zdot: Callable[[float], ArrayLike],
                   name: str = "z") -> VectorFunction:
    """Wrap functions of one real ``s`` (a number or a vector each) as a VectorFunction.

    Examples
    --------
    >>> import math
    >>> f = from_callables(lambda s: [math.sin(s), s], lambda s: [math.cos(s), 1.0])
    >>> f.n, f.derivative(0.0).tolist(), jensen(f, gamma=1.0).holds
    (2, [1.0, 1.0], True)
    """
    n = np.atleast_1d(np.asarray(z(0.0), dtype=float)).size

    def pointwise(fun: Callable[[float], ArrayLike]) -> _Curve:
        return lambda s: np.array([np.atleast_1d(np.asarray(fun(float(x)), dtype=float))
                                   for x in s]).reshape(len(s), -1)

    return VectorFunction(name, pointwise(z), pointwise(zdot), n)


def random_spd(n: int, seed: int = 0, condition: float = 10.0) -> np.ndarray:
    """Return a seeded random SPD ``n x n`` matrix, eigenvalues geometric over ``[1, condition]``.

    Examples
    --------
    >>> X = random_spd(3, seed=1, condition=100.0)
    >>> [round(float(v), 6) for v in np.linalg.eigvalsh(X)], bool(np.allclose(X, X.T))
    ([1.0, 10.0, 100.0], True)
    """
    n, condition = integer("n", n, minimum=1), finite_scalar("condition", condition)
    if condition < 1:
        raise ValueError(f"condition must be >= 1; got {condition:g}")
    Qm = np.linalg.qr(np.random.default_rng(seed).standard_normal((n, n)))[0]
    return (Qm * np.geomspace(1.0, condition, n)) @ Qm.T


def _quadratic_integral(f: VectorFunction, a: float, b: float, X: ArrayLike | None = None
                       ) -> tuple[float, float]:
    """``int_a^b zdot^T X zdot ds`` and its error: Gauss-Legendre, 32 to 2048 nodes."""
    Xm, a, b = _spd("X", X, _n(f)), finite_scalar("a", a), finite_scalar("b", b)
    if b == a:
        return 0.0, 0.0

    def level(m: int) -> float:
        x, w = np.polynomial.legendre.leggauss(m)
        d = f.derivative(0.5 * (b - a) * x + 0.5 * (a + b))
        return 0.5 * (b - a) * float(w @ np.einsum("ij,jk,ik->i", d, Xm, d))

    m, prev = 64, level(32)
    while True:
        cur = level(m)
        if abs(cur - prev) <= _QUAD_RTOL * max(1.0, abs(cur)) or m >= 2048:
            return cur, abs(cur - prev)
        m, prev = 2 * m, cur


def split_matrix(Y: ArrayLike, *, printed: bool = False) -> np.ndarray:
    """Return ``M`` of Lemma 3, the quadratic form in ``col(z(t-h1), z(t-tau), z(t-h2))``.

    ``M = [[-Y, Y, 0], [Y, -2Y, Y], [0, Y, -Y]]``, as the proof of Theorem 1 uses it in
    eq. (19); ``printed=True`` gives the statement's misprint, ``+Y`` in the (3, 3) entry.

    Examples
    --------
    >>> split_matrix([[1.0]]).tolist()
    [[-1.0, 1.0, 0.0], [1.0, -2.0, 1.0], [0.0, 1.0, -1.0]]
    >>> float(split_matrix([[1.0]], printed=True)[2, 2])  # docs/errata.md E7
    1.0
    """
    Ym = _spd("Y", Y)
    Z = np.zeros_like(Ym)
    return np.block([[-Ym, Ym, Z], [Ym, -2 * Ym, Ym], [Z, Ym, Ym if printed else -Ym]])


@dataclass(frozen=True)
class Bound:
    """Both sides of an integral inequality ``lhs <= rhs``, evaluated on one function.

    ``lhs``: the integral (quadrature, error ``quadrature_error``); ``rhs``: ``samples^T M
    samples``, ``samples`` being ``col(z(t), z(t-gamma))`` (Lemma 2) or ``zeta`` (Lemma 3);
    ``terms = |samples|^T |M| |samples|`` sets the rounding error of ``rhs``.

    Examples
    --------
    >>> b = jensen(random_function("trigonometric", n=2, seed=0), gamma=1.0)
    >>> b.lemma, round(b.lhs, 4), round(b.rhs, 4)
    ('Lemma 2 (Jensen)', -13.7862, -12.3061)
    >>> b.holds, b.gap > 0, b.samples.shape
    (True, True, (4,))
    """

    lemma: str
    lhs: float
    rhs: float
    quadrature_error: float
    samples: np.ndarray
    terms: float = 0.0

    @property
    def gap(self) -> float:
        """``rhs - lhs``: non-negative when the inequality holds."""
        return self.rhs - self.lhs

    @property
    def tolerance(self) -> float:
        """Round-off allowance for :attr:`holds`.

        10 quadrature errors, 1e-12 of the sides, twice ``2 m eps`` :attr:`terms` (Higham 2002).
        """
        return (10 * self.quadrature_error + 1e-12 * max(1.0, abs(self.lhs), abs(self.rhs))
                + 4 * self.samples.size * float(np.finfo(float).eps) * self.terms)

    @property
    def holds(self) -> bool:
        """Whether ``lhs <= rhs`` up to :attr:`tolerance`."""
        return bool(self.lhs <= self.rhs + self.tolerance)

    @property
    def relative_gap(self) -> float:
        """``gap / max(|lhs|, |rhs|)`` (0 when both sides vanish)."""
        scale = max(abs(self.lhs), abs(self.rhs))
        return self.gap / scale if scale > 0 else 0.0

    def __str__(self) -> str:
        verdict = "holds" if self.holds else "FAILS"
        return (f"{self.lemma}: {num(self.lhs, 6)} <= {num(self.rhs, 6)} {verdict} "
                f"(gap {num(self.gap, 3)}, quadrature error {num(self.quadrature_error, 1)})")


def jensen(f: VectorFunction, gamma: float = 1.0, X: ArrayLike | None = None, t: float = 0.0
           ) -> Bound:
    """Evaluate Lemma 2 (Jensen) for ``z = f`` on ``[t - gamma, t]``.

    ``gamma > 0`` is the interval's length, ``t`` its right end (the lemma is invariant under
    shifts of ``t``), ``X = X^T > 0`` the weight (default the identity).

    Examples
    --------
    Lemma 2, eq. (1), on a smooth function, and its equality case, an affine ``z``:

    >>> b = jensen(random_function("polynomial", n=2, seed=3), gamma=0.5)
    >>> b.holds, b.gap > 0
    (True, True)
    >>> abs(jensen(affine_function([1.0, 2.0], [3.0, -1.0]), gamma=0.5).gap) < 1e-12
    True
    """
    gamma = finite_scalar("gamma", gamma, minimum=0.0)
    Xm, t = _spd("X", X, _n(f)), finite_scalar("t", t)
    return _bound("Lemma 2 (Jensen)", f, Xm, gamma, [t, t - gamma],  # eq. (1)'s right side
                  np.block([[-Xm, Xm], [Xm, -Xm]]), f"gamma = {gamma:g}, t = {t:g}")


def split_bound(f: VectorFunction, h1: float, h2: float, tau: float, Y: ArrayLike | None = None,
                t: float = 0.0, *, printed: bool = False) -> Bound:
    """Evaluate Lemma 3 (the split bound) for ``z = f`` on ``[t - h2, t - h1]``.

    ``h1 < h2`` bound the delay ``tau = tau(t)``, ``h1 <= tau <= h2``; ``Y = Y^T > 0`` is the
    weight (default the identity); ``t`` the current time (the lemma is invariant under its
    shifts); ``printed=True`` uses the statement's misprint ``+Y`` in the (3, 3) entry.

    Examples
    --------
    Lemma 3, eq. (2), on an affine ``z``: the gap is ``2 (tau - h1)(h2 - tau) v^T Y v``,
    zero with ``tau`` at either end of ``[h1, h2]``:

    >>> f = affine_function([1.0, 0.0], [0.5, -1.0])  # v^T v = 1.25
    >>> b = split_bound(f, h1=0.0, h2=1.0, tau=0.5)
    >>> b.holds, round(b.gap, 12)  # 2 * 0.5 * 0.5 * 1.25
    (True, 0.625)
    >>> abs(split_bound(f, 0.0, 1.0, tau=1.0).gap) < 1e-12
    True

    The misprinted statement (``docs/errata.md`` E7) is a weaker bound:

    >>> g = random_function("trigonometric", n=2, seed=0)
    >>> split_bound(g, 0.2, 1.0, 0.6, printed=True).rhs >= split_bound(g, 0.2, 1.0, 0.6).rhs
    True
    """
    h1, h2, tau, t = (finite_scalar(k, v)
                      for k, v in (("h1", h1), ("h2", h2), ("tau", tau), ("t", t)))
    if not h1 < h2:
        raise ValueError(f"Lemma 3 needs h1 < h2 (a non-empty interval); got h1 = {h1:g}, "
                         f"h2 = {h2:g}")
    if not h1 <= tau <= h2:
        raise ValueError(f"Lemma 3 needs h1 <= tau <= h2; got tau = {tau:g} outside "
                         f"[{h1:g}, {h2:g}]")
    Ym = _spd("Y", Y, _n(f))
    return _bound("Lemma 3 as printed (+Y)" if printed else "Lemma 3 (split bound)", f, Ym,
                  h2 - h1, [t - h1, t - tau, t - h2], split_matrix(Ym, printed=printed),
                  f"h1 = {h1:g}, h2 = {h2:g}, tau = {tau:g}, t = {t:g}")


def _bound(lemma: str, f: VectorFunction, M: np.ndarray, width: float, times: list[float],
           form: np.ndarray, where: str) -> Bound:
    """``-width int zdot^T M zdot`` from ``times[-1]`` to ``times[0]`` against the ``form``."""
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            # each piece between samples apart, so that the quadrature sees smooth integrands
            value, error = (sum(v) for v in zip(*[_quadratic_integral(f, a, b, M) for b, a in
                                                 pairwise(times)], strict=True))
            samples = np.concatenate([f(s) for s in times])
            rhs, a = float(samples @ form @ samples), np.abs(samples)
            lhs, err = -width * value, width * error
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None
    if not all(np.isfinite([lhs, rhs, err])):
        raise ValueError(f"{where}: the sides of {lemma} overflow (lhs {lhs:g}, rhs {rhs:g}); "
                         "use a shorter interval")
    return Bound(lemma, lhs, rhs, err, samples, float(a @ np.abs(form) @ a))


def _n(f: object) -> int:
    """Return ``f.n``, or a ``ValueError`` naming ``f`` when it is no :class:`VectorFunction`."""
    if not isinstance(f, VectorFunction):
        raise ValueError(f"f must be a VectorFunction (as random_function returns); got "
                         f"{type(f).__name__}")
    return f.n


def _spd(name: str, M: ArrayLike | None, n: int | None = None) -> np.ndarray:
    """Return ``M`` (the identity when None) after checking it is symmetric positive definite."""
    if M is None:
        if n is None:
            raise ValueError(f"{name} is required")
        return np.eye(n)
    Mm = real_array(name, M)
    Mm = Mm.reshape(1, 1) if Mm.ndim == 0 else Mm
    if Mm.ndim != 2 or Mm.shape[0] != Mm.shape[1]:
        raise ValueError(f"{name} must be a square matrix; got shape {Mm.shape}")
    if n is not None and Mm.shape != (n, n):
        raise ValueError(f"{name} must be n x n = {n} x {n} to match z; got shape {Mm.shape}")
    if (asym := np.abs(Mm - Mm.T).max()) > 1e-12 * max(1.0, float(np.abs(Mm).max())):
        raise ValueError(f"{name} must be symmetric; max |{name} - {name}^T| = {asym:.3g}")
    if (low := float(np.linalg.eigvalsh((Mm + Mm.T) / 2).min())) <= 0:
        raise ValueError(f"{name} must be positive definite; its smallest eigenvalue is {low:.3g}")
    return (Mm + Mm.T) / 2
