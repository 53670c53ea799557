r"""Theorem 1's Lyapunov-Krasovskii functional on a history ``z(s)``: every step of the proof.

On a history in ``R^d`` (:class:`lessonlib.inequalities.VectorFunction`) and delays
``tau_k(t)``: ``V_1..V_4`` of eq. (14) by quadrature, their derivatives by central differences
against eq. (15), the inequalities of eqs. (16)-(20) (printed or sound V_4 step) and ``V-dot``
along the solution beside eq. (20)'s bound, for a certificate dict ``P, Q1.., R1.., S12..``.

>>> import numpy as np, lessonlib as ll
>>> s = ll.examples.repaired().system
>>> V = Functional.of(s, random_certificate(s, seed=0), [0.2, 0.1, 0.1])
>>> z = ll.inequalities.random_function("trigonometric", n=4, seed=0)
>>> taus = ll.examples.delay_profiles([0.2, 0.1, 0.1], "time-varying", [0.5, 0.5, 0.5])
>>> bool(np.allclose(V.derivative(z, taus, 1.0).as_tuple(), V.formulas(z, taus, 1.0).as_tuple(),
...                  rtol=1e-6, atol=1e-9))
True
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ... import inequalities, theorem1
from ...inequalities import VectorFunction
from ...system import MultiAgentSystem

NODES, PIECE = 24, 0.02  # Gauss-Legendre nodes per piece, the longest piece


def integral(f: VectorFunction, a: float, b: float, M: np.ndarray, *, derivative: bool = True,
             weight: Callable[[np.ndarray], np.ndarray] | None = None) -> float:
    """Return ``int_a^b w(s) y^T M y ds``, ``y = zdot`` (or ``z``), by composite Gauss-Legendre.

    >>> f = inequalities.affine_function([0.0], [2.0])
    >>> round(integral(f, 0.0, 3.0, np.eye(1)), 12)  # 4 * 3
    12.0
    """
    if a == b:
        return 0.0
    x, wq = np.polynomial.legendre.leggauss(NODES)
    edges = np.linspace(a, b, max(1, int(np.ceil(abs(b - a) / PIECE))) + 1)
    half, mid = np.diff(edges)[:, None] / 2, (edges[:-1] + edges[1:])[:, None] / 2
    s, ws = (mid + half * x).ravel(), (half * wq).ravel()
    y = f.derivative(s) if derivative else f(s)
    return float((ws if weight is None else ws * weight(s)) @ np.einsum("ij,jk,ik->i", y, M, y))


class _Terms(NamedTuple):
    """``V_1 .. V_4`` (or their derivatives) and their sum."""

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
        return tuple(self)


@dataclass(frozen=True)
class Functional:
    """The functional (13)-(14), dense ``d x d`` matrices (``I kron X`` put in); see :meth:`of`."""

    P: np.ndarray
    Q: tuple[np.ndarray, ...]
    R: tuple[np.ndarray, ...]
    S: Mapping[tuple[int, int], np.ndarray]
    taubar: np.ndarray

    @classmethod
    def of(cls, system: MultiAgentSystem, certificate: Mapping[str, ArrayLike],
           taubar: ArrayLike) -> Functional:
        """Build it from a certificate dict (``n x n``: ``I kron X``; ``d x d``: full)."""
        X, r = theorem1._certificate_matrices(system, certificate), system.r
        tb = np.asarray(taubar, dtype=float)
        if tb.shape != (r,):
            raise ValueError(f"taubar needs one bound per edge, shape ({r},); got {tb.shape}")
        return cls(X["P"], tuple(X[f"Q{k + 1}"] for k in range(r)),
                   tuple(X[f"R{k + 1}"] for k in range(r)),
                   {(k, j): X[f"S{k + 1}{j + 1}"] for k, j in theorem1.pairs(r)}, tb)

    def value(self, z: VectorFunction, taus: Sequence, t: float) -> _Terms:
        """Return ``V_1 .. V_4`` of eq. (14) at time ``t`` for the history ``z``."""
        zt = z(t)
        V2 = sum(integral(z, t - float(tau(t)), t, Q, derivative=False)
                 for tau, Q in zip(taus, self.Q, strict=True))
        # int_{-tb}^0 int_{t+theta}^t g ds dtheta = int_{t-tb}^t (s - t + tb) g(s) ds
        V3 = sum(tb * integral(z, t - tb, t, R, weight=lambda s, tb=tb: s - t + tb)
                 for tb, R in zip(self.taubar, self.R, strict=True))
        V4 = 0.0
        for (k, j), S in self.S.items():
            a, b = max(self.taubar[k], self.taubar[j]), min(self.taubar[k], self.taubar[j])
            V4 += (a - b) * (integral(z, t - a, t - b, S, weight=lambda s, a=a, b=b:
                                      np.minimum(s - t + a, a - b))
                             + (a - b) * integral(z, t - b, t, S))
        return _Terms(float(zt @ self.P @ zt), float(V2), float(V3), float(V4))

    def derivative(self, z: VectorFunction, taus: Sequence, t: float, h: float = 1e-4) -> _Terms:
        """Return ``d/dt`` of each part by a five-point central difference of :meth:`value`."""
        at = [np.array(self.value(z, taus, t + k * h).as_tuple()) for k in (-2, -1, 1, 2)]
        return _Terms(*((at[0] - 8 * at[1] + 8 * at[2] - at[3]) / (12 * h)).tolist())

    def formulas(self, z: VectorFunction, taus: Sequence, t: float,
                 zdot: ArrayLike | None = None) -> _Terms:
        """Return the derivatives as printed in eq. (15), with ``zdot(t)`` (default: ``z``'s)."""
        zt = z(t)
        zd = z.derivative(t) if zdot is None else np.asarray(zdot, dtype=float)
        V2 = sum(zt @ Q @ zt - (1 - float(tau.derivative(t))) * z(t - float(tau(t))) @ Q
                 @ z(t - float(tau(t))) for tau, Q in zip(taus, self.Q, strict=True))
        V3 = sum(tb * tb * zd @ R @ zd - tb * integral(z, t - tb, t, R)
                 for tb, R in zip(self.taubar, self.R, strict=True))
        V4 = sum((w := self.taubar[k] - self.taubar[j]) ** 2 * zd @ S @ zd
                 - w * integral(z, t - self.taubar[k], t - self.taubar[j], S)
                 for (k, j), S in self.S.items())
        return _Terms(float(2 * zt @ self.P @ zd), float(V2), float(V3), float(V4))


class _Step(NamedTuple):
    """One inequality of the proof, evaluated: ``left <= right`` should hold."""

    equation: str  # "(17)", "(18)", "(19)" or "sound"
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


def steps(functional: Functional, z: VectorFunction, taus: Sequence, mu: ArrayLike, t: float,
          variant: str = "sound") -> list[_Step]:
    """Return the inequalities from eq. (16) to eq. (20) at ``t``: rate bounds, Lemma 3, V_4.

    ``variant="paper"`` takes the printed route for the ``S_kj`` terms (eq. (17)'s
    replacement, then Lemma 2 on it, eq. (18)); ``"sound"`` applies Lemma 2 as it stands.
    """
    if variant not in theorem1.VARIANTS:
        raise ValueError(f"variant must be one of {theorem1.VARIANTS}; got {variant!r}")
    F, m, zt = functional, np.asarray(mu, dtype=float), z(t)
    now = [float(tau(t)) for tau in taus]
    out = [_Step("(17)", f"rate bound, edge {k + 1}", -(1 - float(tau.derivative(t))) * q,
                -(1 - m[k]) * q)
           for k, (tau, Q) in enumerate(zip(taus, F.Q, strict=True))
           for q in [float(z(t - now[k]) @ Q @ z(t - now[k]))]]
    for k, (tb, R) in enumerate(zip(F.taubar, F.R, strict=True)):
        zeta = np.concatenate([zt, z(t - now[k]), z(t - tb)])
        out.append(_Step("(19)", f"Lemma 3 on the R_{k + 1} integral", -tb * integral(
            z, t - tb, t, R), float(zeta @ inequalities.split_matrix(R) @ zeta)))
    for (k, j), S in F.S.items():
        name, (a, b) = f"S_{k + 1}{j + 1}", (F.taubar[k], F.taubar[j])
        stands = -(a - b) * integral(z, t - a, t - b, S)
        if variant == "sound":
            diff = z(t - b) - z(t - a)
            out.append(_Step("sound", f"Lemma 2 on the {name} integral as it stands", stands,
                            float(-diff @ S @ diff)))
            continue
        replaced = -(now[k] - now[j]) * integral(z, t - now[k], t - now[j], S)
        diff = z(t - now[j]) - z(t - now[k])
        out += [_Step("(17)", f"the {name} integral replaced (the V_4 step)", stands, replaced),
                _Step("(18)", f"Lemma 2 on the replaced {name} integral", replaced,
                     float(-diff @ S @ diff))]
    return out


class _AlongSolution(NamedTuple):
    """``V-dot`` along the solution from a history, eq. (20)'s bound and the steps between."""

    vdot: float
    bound: float
    steps: list[_Step]

    @property
    def slack(self) -> float:
        """``bound - vdot``: the sum of the steps' gaps."""
        return self.bound - self.vdot


def along_solution(system: MultiAgentSystem, certificate: Mapping[str, ArrayLike],
                   taubar: ArrayLike, mu: ArrayLike, z: VectorFunction, taus: Sequence,
                   t: float, variant: str = "sound") -> _AlongSolution:
    """Eq. (16) along the solution continuing ``z`` at ``t`` (``zdot = xi Sigma``), and eq. (20)."""
    F = Functional.of(system, certificate, taubar)
    B = theorem1.blocks(system, certificate, F.taubar, np.asarray(mu, dtype=float), variant)
    S = np.concatenate([z(t), *(z(t - x) for tau, tb in zip(taus, F.taubar, strict=True)
                                for x in (float(tau(t)), tb))])  # Sigma(t) of eq. (20)
    return _AlongSolution(F.formulas(z, taus, t, zdot=B.xi @ S).total, float(S @ B.compact @ S),
                         steps(F, z, taus, mu, t, variant))


def step_history(d: int, at: float, width: float, seed: int = 0) -> VectorFunction:
    """Return ``z(s) = c + v tanh((s - at) / width)``: a history moving only near ``s = at``.

    >>> bool(abs(step_history(2, at=1.0, width=0.01).derivative(0.0)).max() < 1e-80)
    True
    """
    if not width > 0:
        raise ValueError(f"width must be positive; got {width}")
    c, v = np.random.default_rng(seed).standard_normal((2, d))
    return VectorFunction(f"a step of width {width:g} at s = {at:g}",
                          lambda s: c + np.tanh((s[:, None] - at) / width) * v,
                          lambda s: v / np.cosh((s[:, None] - at) / width) ** 2 / width, d)


def random_certificate(system: MultiAgentSystem, seed: int = 0, structure: str = "kron"
                       ) -> dict[str, np.ndarray]:
    """Return seeded random positive definite ``P, Q_k, R_k, S_kj`` as a certificate dict.

    >>> import lessonlib as ll
    >>> list(random_certificate(ll.examples.repaired().system))[:4]
    ['P', 'Q1', 'Q2', 'Q3']
    """
    theorem1.checked(system, "sound", structure)
    size = system.n if structure == "kron" else (system.N - 1) * system.n
    names = ["P", *(f"{L}{k + 1}" for L in "QR" for k in range(system.r)),
             *(f"S{k + 1}{j + 1}" for k, j in theorem1.pairs(system.r))]
    return {name: inequalities.random_spd(size, seed=1000 * seed + i)
            for i, name in enumerate(names)}
