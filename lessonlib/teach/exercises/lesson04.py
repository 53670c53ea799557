"""Exercises of lesson 04 (Theorem 1): derivations checked on numbers, and pieces of the LMI.

A derivation is given as a Python function and evaluated at seeded random points, so any
equivalent form counts; the reference is computed independently (a finite difference of the
functional, a quadrature, the numpy transcription of the LMI).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import delays, inequalities, lemma1, theorem1
from ..._validate import as_system
from ...system import MultiAgentSystem
from ._template import Hint, Mark, call, close, exercise, function, matrix, number


def _integral(z: inequalities.VectorFunction, a: float, b: float, Q: np.ndarray) -> float:
    """``int_a^b z(s)^T Q z(s) ds`` by 64-point Gauss-Legendre (z is smooth)."""
    x, w = np.polynomial.legendre.leggauss(64)
    values = z(0.5 * (b - a) * x + 0.5 * (a + b))
    return 0.5 * (b - a) * float(w @ np.einsum("ij,jk,ik->i", values, Q, values))


@exercise("04.1", "the derivative of V_2", max_score=2)
def check_derivative_of_V2(dV2: Any) -> Mark:
    """Exercise 04.1: ``dV2(z_now, z_delayed, tau_rate, Q)``, d/dt of ``int_{t-tau(t)}^t z^T Q z``.

    Checked against a central difference of the integral for random smooth ``z``, ``Q > 0``
    and time-varying ``tau(t)``.

    Examples
    --------
    >>> check_derivative_of_V2(lambda z, zd, rate, Q: z @ Q @ z).status
    'not yet'
    """
    f = function(dV2, "function dV2(z_now, z_delayed, tau_rate, Q)")
    rng = np.random.default_rng(41)
    right, no_chain = 0, 0
    for trial in range(6):
        n = int(rng.integers(1, 4))
        z = inequalities.random_function("trigonometric", n=n, seed=trial)
        Q = inequalities.random_spd(n, seed=trial)
        top = float(rng.uniform(0.2, 1.0))
        tau = delays.Sinusoidal(0.75 * top, 0.25 * top, float(rng.uniform(0.2, 1.0)),
                                float(rng.uniform(0, 6)))
        t, h = float(rng.uniform(1.0, 3.0)), 1e-4
        reference = (_integral(z, t + h - float(tau(t + h)), t + h, Q)
                     - _integral(z, t - h - float(tau(t - h)), t - h, Q)) / (2 * h)
        z_now, z_del, rate = z(t), z(t - float(tau(t))), float(tau.derivative(t))
        got = number(call(f, z_now, z_del, rate, Q), "dV2's value")
        right += abs(got - reference) <= 1e-6 * max(1.0, abs(reference))
        no_chain += abs(got - (z_now @ Q @ z_now - z_del @ Q @ z_del)) <= 1e-9 * max(1, abs(got))
    if right == 6:
        return Mark(2, "it matches a finite difference of V_2 in 6 random cases with "
                    "time-varying delays.", dV2)
    if no_chain == 6:
        return Mark(0, "wrong: the Leibniz rule without the chain rule; the lower limit "
                    "t - tau(t) moves at the rate 1 - tau'(t)")
    return Mark(0, "wrong: it does not match a finite difference of V_2; differentiate "
                "int_{a(t)}^{t} g(s) ds with the Leibniz rule, a(t) = t - tau(t)")


@exercise("04.2", "Lemma 2 on the V_4 term as it stands", max_score=2)
def check_jensen_on_V4(bound: Any) -> Mark:
    """Exercise 04.2: ``bound(z_far, z_near, S)`` for ``-(tb_k - tb_j) int zdot^T S zdot``.

    The integral runs over ``[t - taubar_k, t - taubar_j]``; ``z_far = z(t - taubar_k)``,
    ``z_near = z(t - taubar_j)``; Lemma 2's bound is asked for.

    Examples
    --------
    >>> check_jensen_on_V4(lambda zf, zn, S: 0.0).evidence["score"]  # true, but not Lemma 2
    0
    """
    f = function(bound, "function bound(z_far, z_near, S)")
    rng = np.random.default_rng(42)
    right = 0
    for trial in range(9):
        n = int(rng.integers(1, 4))
        z = inequalities.random_function(("trigonometric", "damped oscillation",
                                          "polynomial")[trial % 3], n=n, seed=trial)
        S = inequalities.random_spd(n, seed=50 + trial)
        t = float(rng.uniform(0.0, 1.0))
        far, near = sorted(rng.uniform(0.05, 1.5, 2))[::-1]
        zf, zn = z(t - far), z(t - near)
        got = number(call(f, zf, zn, S), "bound's value")
        right += abs(got + (zn - zf) @ S @ (zn - zf)) <= 1e-9 * max(1.0, abs(got))
    if right == 9:
        return Mark(2, "Lemma 2 with gamma = taubar_k - taubar_j on the window as it stands: "
                    "the S_kj terms couple z(t - taubar_k) and z(t - taubar_j).", bound)
    return Mark(0, "wrong: not Lemma 2's quadratic form in the two end points of the window "
                "[t - taubar_k, t - taubar_j]")


@exercise("04.3", "the Schur complement", max_score=1)
def check_schur_complement(schur: Any) -> Mark:
    """Exercise 04.3: ``schur(Pi, xi, Gamma)``, the Schur complement of ``-Gamma`` in (8).

    Examples
    --------
    >>> check_schur_complement(lambda Pi, xi, G: Pi).status
    'not yet'
    """
    f = function(schur, "function schur(Pi, xi, Gamma)")
    rng = np.random.default_rng(43)
    for trial in range(5):
        d, size = int(rng.integers(2, 4)), int(rng.integers(4, 7))
        Pi = rng.standard_normal((size, size))
        Pi, xi = Pi + Pi.T, rng.standard_normal((d, size))
        G = inequalities.random_spd(d, seed=trial)
        got = matrix(call(f, Pi, xi, G), (size, size), "Schur complement")
        if close(got, Pi - xi.T @ G @ xi, 1e-9):
            return Mark(0, "wrong: a sign; the block D = -Gamma has D^{-1} = -Gamma^{-1}")
        if not close(got, Pi + xi.T @ G @ xi, 1e-9):
            return Mark(0, "wrong: write LMI (8) as [[Pi, C^T], [C, D]] and name C and D first")
    return Mark(1, "Pi - (xi^T Gamma)(-Gamma)^{-1}(Gamma xi), on 5 random matrices.", schur)


@exercise("04.4", "a common Lyapunov matrix", max_score=2)
def check_common_lyapunov(system: MultiAgentSystem, P: Any) -> Mark:
    """Exercise 04.4: ``P > 0`` with ``(A - l BK)^H P + P (A - l BK) < 0`` for every mode ``l``.

    A point per mode, up to the two points.

    Examples
    --------
    >>> import lessonlib as ll
    >>> check_common_lyapunov(ll.examples.repaired(), [[1.0, 0.0], [0.0, -1.0]]).status
    'not yet'
    """
    system = as_system(system)
    if not lemma1.modes(system).hurwitz:
        raise ValueError("this system has an unstable mode: no Lyapunov matrix exists")
    n = system.n
    Pm = matrix(P, (n, n), f"P (shape ({n}, {n}))")
    if not close(Pm, Pm.T, 1e-12):
        raise Hint("P must be symmetric")
    if np.linalg.eigvalsh(Pm).min() <= 0:
        return Mark(0, "wrong: P must be positive definite")
    scale = max(1.0, float(np.abs(Pm).max()) * (1 + float(np.abs(system.A).max()
                                                           + np.abs(system.BK).max())))
    good = 0
    lam = np.linalg.eigvals(system.reduced_laplacian)
    for li in lam:
        H = (system.A - li * system.BK).conj().T @ Pm + Pm @ (system.A - li * system.BK)
        good += float(np.linalg.eigvalsh((H + H.conj().T) / 2).max()) < -1e-9 * scale
    if good == len(lam):
        return Mark(2, "one P decreases w^T P w along every mode: what I kron P needs.", Pm)
    return Mark(2 * good // len(lam), f"{len(lam) - good} of {len(lam)} modes A - lambda_i BK "
                "do not decrease w^T P w; a Riccati solution of lesson 02 may help")


@exercise("04.5", "xi and Gamma, eqs. (9) and (10)", max_score=2)
def check_xi_and_gamma(xi_matrix: Any, gamma_matrix: Any) -> Mark:
    """Exercise 04.5: ``xi_matrix(A0, Ak)`` (eq. (10)) and ``gamma_matrix(R, S, taubar)`` (eq. (9)).

    Both run on random systems of 2 to 4 agents and 1 to 2 states beside the numpy
    transcription :func:`lessonlib.theorem1.blocks`; a point each.

    Examples
    --------
    >>> import numpy as np
    >>> check_xi_and_gamma(lambda A0, Ak: np.hstack([A0, *Ak]), lambda R, S, tb: sum(R)).status
    'not yet'
    """
    fx, fg = function(xi_matrix, "xi_matrix(A0, Ak)"), function(gamma_matrix, "gamma_matrix")
    rng = np.random.default_rng(45)
    ok = {"xi": True, "Gamma": True}
    for seed in range(4):
        N, n = int(rng.integers(2, 5)), int(rng.integers(1, 3))
        adj = (rng.random((N, N)) < 0.6) * rng.uniform(0.5, 2, (N, N)) + np.eye(N, k=-1)
        np.fill_diagonal(adj, 0)
        s = MultiAgentSystem(rng.standard_normal((n, n)), np.eye(n),
                             rng.standard_normal((n, n)), adj)
        cert = {name: inequalities.random_spd(n, seed=seed * 50 + i) for i, name in
                enumerate(["P", *(f"{L}{k + 1}" for L in "QR" for k in range(s.r)),
                           *(f"S{k + 1}{j + 1}" for k, j in theorem1.pairs(s.r))])}
        taubar = rng.uniform(0, 1, s.r)
        want = theorem1.blocks(s, cert, taubar, 0.5)
        big = {name: np.kron(np.eye(N - 1), X) for name, X in cert.items()}
        R = [big[f"R{k + 1}"] for k in range(s.r)]
        S = {(k, j): big[f"S{k + 1}{j + 1}"] for k, j in theorem1.pairs(s.r)}
        rel = s.relative_system
        ok["xi"] &= close(call(fx, rel.A0, rel.Ak), want.xi, 1e-9)
        ok["Gamma"] &= close(call(fg, R, S, taubar), want.Gamma, 1e-9)
    if all(ok.values()):
        return Mark(2, "both agree with the numpy transcription on 4 random systems.")
    wrong = " and ".join(name for name, good in ok.items() if not good)
    return Mark(sum(ok.values()), f"wrong: {wrong} disagree(s) with eqs. (9)-(10) on random "
                "systems (remember the zero blocks of z(t - taubar_k) in xi)")
