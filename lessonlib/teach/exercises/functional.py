r"""Theorem 1's Lyapunov-Krasovskii functional evaluated on functions: every step of the proof.

Lesson 04 derives ``V-dot`` term by term, eqs. (13)-(20). This module evaluates each
expression of that derivation on an actual smooth history ``z(s)`` (a
:class:`lessonlib.inequalities.VectorFunction` with values in ``R^d``, ``d = (N - 1) n``)
and actual delays ``tau_k(t)`` (:class:`lessonlib.delays.DelayProfile`), so that each step is
a number that can be checked:

* :meth:`Functional.value`: ``V_1 .. V_4`` of eq. (14) by composite Gauss-Legendre
  quadrature (the double integrals written as weighted single ones);
* :meth:`Functional.derivative`: their time derivatives by a five-point central difference
  of that quadrature, an independent check of :meth:`Functional.formulas`, the printed eq. (15);
* :func:`steps`: the inequalities that take eq. (16) to eq. (20) (the rate bound, Lemma 3
  on each ``R_k`` term, Lemma 2 on each ``S_kj`` term, as printed or as it stands), each
  with both sides;
* :func:`along_solution`: ``V-dot`` along the solution of eq. (7) that continues this
  history (eq. (16) with ``zdot(t) = xi Sigma(t)``), beside the bound
  ``Sigma^T (Pi + xi^T Gamma xi) Sigma`` of eq. (20); the bound minus ``V-dot`` is exactly
  the sum of the gaps of the steps.

For example, each formula of eq. (15) against a finite difference of the functional:

>>> import numpy as np, lessonlib as ll
>>> from lessonlib.teach.exercises import functional as lk
>>> s = ll.examples.repaired().system
>>> cert = lk.random_certificate(s, seed=0)
>>> z = ll.inequalities.random_function("trigonometric", n=4, seed=0)
>>> taus = ll.examples.delay_profiles([0.2, 0.1, 0.1], "time-varying", [0.5, 0.5, 0.5])
>>> V = lk.Functional.of(s, cert, [0.2, 0.1, 0.1])
>>> fd, printed = V.derivative(z, taus, 1.0), V.formulas(z, taus, 1.0)
>>> bool(np.allclose(fd.as_tuple(), printed.as_tuple(), rtol=1e-6, atol=1e-9))
True
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ... import inequalities, theorem1
from ...delays import DelayProfile
from ...inequalities import VectorFunction
from ...system import MultiAgentSystem

#: Gauss-Legendre nodes per piece, and the longest piece of the composite rule.
NODES, PIECE = 24, 0.02


def _nodes(a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre nodes and weights on ``[a, b]`` (none when ``a == b``)."""
    if b == a:
        return np.zeros(0), np.zeros(0)
    pieces = max(1, int(np.ceil(abs(b - a) / PIECE)))
    x, w = np.polynomial.legendre.leggauss(NODES)
    edges = np.linspace(a, b, pieces + 1)
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[:-1] + edges[1:])
    s = (mid[:, None] + half[:, None] * x[None, :]).ravel()
    ws = (half[:, None] * w[None, :]).ravel()
    return s, ws


def _quadratic(values: np.ndarray, M: np.ndarray) -> np.ndarray:
    return np.einsum("ij,jk,ik->i", values, M, values)


def integral(f: VectorFunction, a: float, b: float, M: np.ndarray, *, derivative: bool = True,
             weight=None) -> float:
    """Return ``int_a^b w(s) y(s)^T M y(s) ds``, ``y = zdot`` (or ``z``), a signed integral."""
    s, ws = _nodes(a, b)
    if s.size == 0:
        return 0.0
    y = f.derivative(s) if derivative else f(s)
    wt = ws if weight is None else ws * weight(s)
    return float(wt @ _quadratic(y, M))


@dataclass(frozen=True)
class Terms:
    """The four parts of the functional (or of its derivative) and their sum."""

    V1: float
    V2: float
    V3: float
    V4: float

    @property
    def total(self) -> float:
        """``V_1 + V_2 + V_3 + V_4``."""
        return self.V1 + self.V2 + self.V3 + self.V4

    def as_tuple(self) -> tuple[float, float, float, float]:
        """Return the four parts in order."""
        return (self.V1, self.V2, self.V3, self.V4)


@dataclass(frozen=True)
class Functional:
    """The functional (13)-(14) for dense ``d x d`` matrices (``I kron X`` already embedded).

    Build it with :meth:`of` from a :class:`lessonlib.theorem1.Certificate`.
    """

    P: np.ndarray
    Q: tuple[np.ndarray, ...]
    R: tuple[np.ndarray, ...]
    S: Mapping[tuple[int, int], np.ndarray]
    taubar: np.ndarray

    @classmethod
    def of(cls, system: MultiAgentSystem, certificate: theorem1.Certificate,
           taubar: ArrayLike) -> Functional:
        """Embed the certificate's matrices (``I kron X`` for the kron structure)."""
        c = system.N - 1

        def embed(X: np.ndarray) -> np.ndarray:
            return np.kron(np.eye(c), X) if certificate.structure == "kron" else np.asarray(X)

        tb = np.asarray(taubar, dtype=float)
        if tb.shape != (system.r,):
            raise ValueError(f"taubar needs one bound per edge, shape ({system.r},); got "
                             f"{tb.shape}")
        return cls(embed(certificate.P), tuple(embed(X) for X in certificate.Q),
                   tuple(embed(X) for X in certificate.R),
                   {kj: embed(X) for kj, X in certificate.S.items()}, tb)

    # ------------------------------------------------------------------ the functional
    def _v4_weight(self, k: int, j: int, t: float):
        a, b = max(self.taubar[k], self.taubar[j]), min(self.taubar[k], self.taubar[j])
        return a, b, (lambda s: np.minimum(s - t + a, a - b))

    def value(self, z: VectorFunction, taus: Sequence[DelayProfile], t: float) -> Terms:
        """Return ``V_1 .. V_4`` of eq. (14) at time ``t`` for the history ``z``."""
        zt = z(t)
        V1 = float(zt @ self.P @ zt)
        V2 = sum(integral(z, t - float(tau(t)), t, Q, derivative=False)
                 for tau, Q in zip(taus, self.Q, strict=True))
        # int_{-tb}^0 int_{t+theta}^t g ds dtheta = int_{t-tb}^t (s - t + tb) g(s) ds
        V3 = sum(tb * integral(z, t - tb, t, R, weight=lambda s, tb=tb: s - t + tb)
                 for tb, R in zip(self.taubar, self.R, strict=True))
        V4 = 0.0
        for (k, j), S in self.S.items():
            a, b, weight = self._v4_weight(k, j, t)
            V4 += (a - b) * integral(z, t - a, t - b, S, weight=weight) + \
                (a - b) * (a - b) * integral(z, t - b, t, S)
        return Terms(float(V1), float(V2), float(V3), float(V4))

    def derivative(self, z: VectorFunction, taus: Sequence[DelayProfile], t: float,
                   h: float = 1e-4) -> Terms:
        """Return ``d/dt`` of each part by a five-point central difference of :meth:`value`.

        The error is of order ``h^4`` times the fifth derivative: about 1e-9 relative for
        the delays of the lessons (rates up to 0.9, frequencies up to 40 rad/s).
        """
        at = [np.array(self.value(z, taus, t + k * h).as_tuple()) for k in (-2, -1, 1, 2)]
        slope = (at[0] - 8 * at[1] + 8 * at[2] - at[3]) / (12 * h)
        return Terms(*(float(v) for v in slope))

    def formulas(self, z: VectorFunction, taus: Sequence[DelayProfile], t: float,
                 zdot: ArrayLike | None = None) -> Terms:
        """Return the derivatives as printed in eq. (15), with ``zdot(t)`` (default: ``z``'s)."""
        zt = z(t)
        zd = z.derivative(t) if zdot is None else np.asarray(zdot, dtype=float)
        V1 = float(2 * zt @ self.P @ zd)
        V2 = 0.0
        for tau, Q in zip(taus, self.Q, strict=True):
            zk = z(t - float(tau(t)))
            V2 += float(zt @ Q @ zt - (1 - float(tau.derivative(t))) * zk @ Q @ zk)
        V3 = sum(float(tb * tb * zd @ R @ zd) - tb * integral(z, t - tb, t, R)
                 for tb, R in zip(self.taubar, self.R, strict=True))
        V4 = 0.0
        for (k, j), S in self.S.items():
            w = self.taubar[k] - self.taubar[j]
            V4 += float(w * w * zd @ S @ zd) - w * integral(z, t - self.taubar[k],
                                                            t - self.taubar[j], S)
        return Terms(float(V1), float(V2), float(V3), float(V4))


# ------------------------------------------------------------------------ the steps
@dataclass(frozen=True)
class Step:
    """One inequality of the proof, evaluated: ``left <= right`` should hold."""

    equation: str
    what: str
    left: float
    right: float

    @property
    def gap(self) -> float:
        """``right - left`` (non-negative when the step holds)."""
        return self.right - self.left

    @property
    def holds(self) -> bool:
        """Whether ``left <= right`` up to rounding."""
        return self.gap >= -1e-9 * max(1.0, abs(self.left), abs(self.right))


def steps(functional: Functional, z: VectorFunction, taus: Sequence[DelayProfile],
          mu: ArrayLike, t: float, variant: str = "sound") -> list[Step]:
    """Return the inequalities from eq. (16) to eq. (20) at time ``t``, with both sides.

    ``variant="paper"`` gives the printed route for the ``S_kj`` terms (the replacement of
    eq. (17), then Lemma 2 on the replaced integral, eq. (18)); ``"sound"`` applies Lemma 2 to
    the ``V_4`` integral as it stands.
    """
    theorem1.check_options(variant, "kron")
    F, m = functional, np.asarray(mu, dtype=float)
    out = []
    zt = z(t)
    tau_t = [float(tau(t)) for tau in taus]
    for k, (tau, Q) in enumerate(zip(taus, F.Q, strict=True)):
        zk = z(t - tau_t[k])
        q = float(zk @ Q @ zk)
        out.append(Step("(17)", f"rate bound, edge {k + 1}", -(1 - float(tau.derivative(t))) * q,
                        -(1 - m[k]) * q))
    for k, R in enumerate(F.R):
        tb = F.taubar[k]
        zeta = np.concatenate([zt, z(t - tau_t[k]), z(t - tb)])
        M = inequalities.split_matrix(R)
        out.append(Step("(19)", f"Lemma 3 on the R_{k + 1} integral",
                        -tb * integral(z, t - tb, t, R), float(zeta @ M @ zeta)))
    for (k, j), S in F.S.items():
        name = f"S_{k + 1}{j + 1}"
        as_it_stands = -(F.taubar[k] - F.taubar[j]) * integral(z, t - F.taubar[k],
                                                               t - F.taubar[j], S)
        if variant == "sound":
            diff = z(t - F.taubar[j]) - z(t - F.taubar[k])
            out.append(Step("sound", f"Lemma 2 on the {name} integral as it stands",
                            as_it_stands, float(-diff @ S @ diff)))
        else:
            replaced = -(tau_t[k] - tau_t[j]) * integral(z, t - tau_t[k], t - tau_t[j], S)
            out.append(Step("(17)", f"the {name} integral replaced (the V_4 step)",
                            as_it_stands, replaced))
            diff = z(t - tau_t[j]) - z(t - tau_t[k])
            out.append(Step("(18)", f"Lemma 2 on the replaced {name} integral", replaced,
                            float(-diff @ S @ diff)))
    return out


def sigma(z: VectorFunction, taus: Sequence[DelayProfile], taubar: ArrayLike,
          t: float) -> np.ndarray:
    """``Sigma(t) = col(z(t), z(t - tau_1(t)), z(t - taubar_1), ...)`` of eq. (20)."""
    parts = [z(t)]
    for tau, tb in zip(taus, np.asarray(taubar, dtype=float), strict=True):
        parts += [z(t - float(tau(t))), z(t - tb)]
    return np.concatenate(parts)


@dataclass(frozen=True)
class AlongSolution:
    """``V-dot`` along the solution of eq. (7) from a history, and the bound of eq. (20)."""

    vdot: float
    bound: float
    steps: list[Step]

    @property
    def slack(self) -> float:
        """``bound - vdot``: equal to the sum of the steps' gaps."""
        return self.bound - self.vdot


def along_solution(system: MultiAgentSystem, certificate: theorem1.Certificate,
                   taubar: ArrayLike, mu: ArrayLike, z: VectorFunction,
                   taus: Sequence[DelayProfile], t: float,
                   variant: str = "sound") -> AlongSolution:
    """Eq. (16) along the solution that continues the history ``z`` at ``t``, and eq. (20).

    The solution's derivative at ``t`` is ``zdot(t) = xi Sigma(t)`` (eq. (7)), whatever the
    history's own derivative there; the integrals are over the history.
    """
    F = Functional.of(system, certificate, taubar)
    blocks = theorem1.blocks(system, certificate, F.taubar, np.asarray(mu, dtype=float),
                             variant)
    S = sigma(z, taus, F.taubar, t)
    vdot = F.formulas(z, taus, t, zdot=blocks.xi @ S).total
    return AlongSolution(vdot, float(S @ blocks.compact @ S),
                         steps(F, z, taus, mu, t, variant))


def step_history(d: int, at: float, width: float, seed: int = 0) -> VectorFunction:
    """Return a history moving only near ``s = at``: ``z(s) = c + v tanh((s - at) / width)``.

    Its derivative is concentrated in ``at +- 3 width``, so the integrals of ``zdot`` over
    intervals away from ``at`` are nearly zero (lesson 04 uses it to show the ``V_4`` step).
    """
    if not width > 0:
        raise ValueError(f"width must be positive; got {width}")
    rng = np.random.default_rng(seed)
    c, v = rng.standard_normal((2, d))

    def z(s: np.ndarray) -> np.ndarray:
        return c[None, :] + np.tanh((s[:, None] - at) / width) * v[None, :]

    def zdot(s: np.ndarray) -> np.ndarray:
        return (1.0 / np.cosh((s[:, None] - at) / width) ** 2 / width) * v[None, :]

    return VectorFunction(f"a step of width {width:g} at s = {at:g}", z, zdot, d)


def random_certificate(system: MultiAgentSystem, seed: int = 0,
                       structure: str = "kron") -> theorem1.Certificate:
    """Seeded random positive definite ``P, Q_k, R_k, S_kj`` (for checking identities)."""
    theorem1.check_options("paper", structure)
    size = system.n if structure == "kron" else (system.N - 1) * system.n

    def spd(i: int) -> np.ndarray:
        return inequalities.random_spd(size, seed=1000 * seed + i)

    r = system.r
    return theorem1.Certificate(spd(0), tuple(spd(1 + k) for k in range(r)),
                                tuple(spd(1 + r + k) for k in range(r)),
                                {kj: spd(1 + 2 * r + i) for i, kj in
                                 enumerate(theorem1.pairs(r))}, structure)
