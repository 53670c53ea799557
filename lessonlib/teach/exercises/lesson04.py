"""Exercises of lesson 04 (Theorem 1): derivations checked on numbers, and the LMI itself.

The derivation exercises take the student's formula as a Python function and evaluate it
at seeded random points, so any equivalent form is accepted; the reference is computed
independently (a finite difference of the functional, the quadrature of the integral).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ... import delays, inequalities, lemma1, lmi
from ...system import MultiAgentSystem
from . import functional
from ._template import Hint, Mark, call, close, exercise, function, matrix, number


@exercise("04.1", "the derivative of V_2", max_score=2)
def check_derivative_of_V2(dV2: Any, trials: int = 6, seed: int = 0) -> Mark:
    """Exercise 04.1: ``dV2(z_now, z_delayed, tau_rate, Q)``, the derivative of one V_2 term.

    The term is ``int_{t - tau(t)}^t z(s)^T Q z(s) ds``. The reference is a central
    difference of its quadrature, for seeded random smooth ``z``, ``Q > 0`` and time-varying
    ``tau(t)``. One point for the Leibniz rule without the chain rule (no ``1 - tau'``).

    Examples
    --------
    >>> check_derivative_of_V2(lambda z, zd, rate, Q: z @ Q @ z - (1 - rate) * zd @ Q @ zd
    ...                        ).status
    'correct'
    """
    f = function(dV2, "function dV2(z_now, z_delayed, tau_rate, Q)")
    rng = np.random.default_rng(seed)
    results = []
    for trial in range(trials):
        n = int(rng.integers(1, 4))
        z = inequalities.random_function("trigonometric", n=n, seed=seed + trial)
        Q = inequalities.random_spd(n, seed=seed + trial)
        top = float(rng.uniform(0.2, 1.0))
        tau = delays.Sinusoidal(0.75 * top, 0.25 * top, float(rng.uniform(0.2, 1.0)),
                                float(rng.uniform(0, 6)))
        t = float(rng.uniform(1.0, 3.0))
        h = 1e-4

        def V2(time: float, z=z, Q=Q, tau=tau) -> float:
            return functional.integral(z, time - float(tau(time)), time, Q, derivative=False)

        reference = (V2(t + h) - V2(t - h)) / (2 * h)
        z_now, z_del, rate = z(t), z(t - float(tau(t))), float(tau.derivative(t))
        got = number(call(f, z_now, z_del, rate, Q), "dV2's value")
        no_chain = float(z_now @ Q @ z_now - z_del @ Q @ z_del)
        results.append((got, reference, no_chain))
    if all(abs(g - r) <= 1e-6 * max(1.0, abs(r)) for g, r, _ in results):
        return Mark(2, f"it matches a finite difference of V_2 in {trials} random cases with "
                    "time-varying delays.")
    if all(abs(g - c) <= 1e-9 * max(1.0, abs(c)) for g, _, c in results):
        return Mark(1, "the Leibniz rule is right, but the lower limit t - tau(t) moves at "
                    "the rate 1 - tau'(t): the chain rule is missing")
    return Mark(0, "it does not match a finite difference of V_2: differentiate "
                "int_{a(t)}^{t} g(s) ds with the Leibniz rule, a(t) = t - tau(t)")


def _jensen_cases(trials: int, seed: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray,
                                                         float]]:
    """Seeded (z_far, z_near, S, integral side) on random smooth functions."""
    rng = np.random.default_rng(seed)
    out = []
    for trial in range(trials):
        n = int(rng.integers(1, 4))
        f = inequalities.random_function(("trigonometric", "damped oscillation",
                                          "polynomial")[trial % 3], n=n, seed=seed + trial)
        S = inequalities.random_spd(n, seed=seed + 50 + trial)
        t = float(rng.uniform(0.0, 1.0))
        far, near = sorted(rng.uniform(0.05, 1.5, 2))[::-1]   # taubar_k > taubar_j
        side = -(far - near) * functional.integral(f, t - far, t - near, S)
        out.append((f(t - far), f(t - near), S, side))
    return out


@exercise("04.2", "Lemma 2 on the V_4 term as it stands", max_score=2)
def check_jensen_on_V4(bound: Any, trials: int = 9, seed: int = 0) -> Mark:
    """Exercise 04.2: ``bound(z_far, z_near, S)`` for ``-(tb_k - tb_j) int zdot^T S zdot``.

    The integral runs over ``[t - taubar_k, t - taubar_j]``, ``z_far = z(t - taubar_k)``,
    ``z_near = z(t - taubar_j)``. Full marks for Lemma 2's bound (checked at random points);
    1 point for a valid but weaker bound (it holds on random functions but is not tight on
    affine ones).

    Examples
    --------
    >>> check_jensen_on_V4(lambda zf, zn, S: -(zn - zf) @ S @ (zn - zf)).status
    'correct'
    >>> check_jensen_on_V4(lambda zf, zn, S: 0.0).evidence["score"]
    1
    """
    f = function(bound, "function bound(z_far, z_near, S)")
    cases = _jensen_cases(trials, seed)
    got = [number(call(f, zf, zn, S), "bound's value") for zf, zn, S, _ in cases]
    jensen = [float(-(zn - zf) @ S @ (zn - zf)) for zf, zn, S, _ in cases]
    if all(abs(g - j) <= 1e-9 * max(1.0, abs(j)) for g, j in zip(got, jensen, strict=True)):
        return Mark(2, "Lemma 2 with gamma = taubar_k - taubar_j on the interval as it "
                    "stands: the S_kj terms now couple z(t - taubar_k) and z(t - taubar_j).")
    valid = all(g >= side - 1e-9 * max(1.0, abs(side))
                for g, (_, _, _, side) in zip(got, cases, strict=True))
    if valid:
        return Mark(1, "a true upper bound, but weaker than Lemma 2's: for an affine z both "
                    "sides of Lemma 2 agree, and yours does not")
    return Mark(0, "not an upper bound: on some smooth z it is below the integral side. Apply "
                "Lemma 2 with gamma = taubar_k - taubar_j to the interval [t - taubar_k, "
                "t - taubar_j]")


@exercise("04.3", "the Schur complement", max_score=1)
def check_schur_complement(schur: Any, trials: int = 5, seed: int = 0) -> Mark:
    """Exercise 04.3: ``schur(Pi, xi, Gamma)``, the Schur complement of ``-Gamma`` in the LMI (8).

    Examples
    --------
    >>> check_schur_complement(lambda Pi, xi, G: Pi + xi.T @ G @ xi).status
    'correct'
    """
    f = function(schur, "function schur(Pi, xi, Gamma)")
    rng = np.random.default_rng(seed)
    wrong = None
    for trial in range(trials):
        d, size = int(rng.integers(2, 4)), int(rng.integers(4, 7))
        Pi = rng.standard_normal((size, size))
        Pi = Pi + Pi.T
        xi = rng.standard_normal((d, size))
        G = inequalities.random_spd(d, seed=seed + trial)
        got = matrix(call(f, Pi, xi, G), (size, size), "Schur complement")
        if not close(got, Pi + xi.T @ G @ xi, 1e-9):
            wrong = (got, Pi, xi, G)
            break
    if wrong is None:
        return Mark(1, "Pi - (xi^T Gamma)(-Gamma)^{-1}(Gamma xi) = Pi + xi^T Gamma xi.")
    got, Pi, xi, G = wrong
    if close(got, Pi - xi.T @ G @ xi, 1e-9):
        return Mark(0, "the sign: the complement of the block D = -Gamma is Pi - C^T D^{-1} C, "
                    "and D^{-1} = -Gamma^{-1}")
    if close(got, Pi + xi.T @ np.linalg.solve(G, xi), 1e-9):
        return Mark(0, "the off-diagonal block is xi^T Gamma, not xi^T: both Gammas stay")
    return Mark(0, "not the Schur complement of the lower-right block: write the LMI (8) as "
                "[[Pi, C^T], [C, D]] and name C and D first")


@exercise("04.4", "a common Lyapunov matrix", max_score=2)
def check_common_lyapunov(system: MultiAgentSystem, P: Any) -> Mark:
    """Exercise 04.4: ``P > 0`` with ``(A - l BK)^H P + P (A - l BK) < 0`` for every mode ``l``.

    One point when ``P`` works for some modes but not all.

    Examples
    --------
    >>> import lessonlib as ll
    >>> s = ll.examples.repaired().system
    >>> check_common_lyapunov(s, [[1.0, 0.0], [0.0, -1.0]]).sentence.split(":")[0]
    'P must be positive definite'
    """
    if not lemma1.mode_decomposition(system).hurwitz:
        raise ValueError("this system has an unstable mode: no Lyapunov matrix exists")
    n = system.n
    Pm = matrix(P, (n, n), f"P (shape ({n}, {n}))")
    if not close(Pm, Pm.T, 1e-12):
        raise Hint("P must be symmetric")
    if np.linalg.eigvalsh(Pm).min() <= 0:
        return Mark(0, "P must be positive definite: its smallest eigenvalue is not positive")
    lam = np.linalg.eigvals(system.reduced_laplacian)
    worst = []
    for li in lam:
        F = system.A - li * system.BK
        H = F.conj().T @ Pm + Pm @ F
        worst.append(float(np.linalg.eigvalsh((H + H.conj().T) / 2).max()))
    scale = max(1.0, float(np.abs(Pm).max()) * max(1.0, float(np.abs(system.A).max()
                                                               + np.abs(system.BK).max())))
    good = [w < -1e-9 * scale for w in worst]
    if all(good):
        return Mark(2, "one P decreases w^T P w along every mode: the restriction that "
                    "I kron P imposes is met.", Pm)
    bad = sum(not g for g in good)
    return Mark(1 if any(good) else 0, f"{bad} of {len(good)} modes A - lambda_i BK have "
                "(A - lambda_i BK)^T P + P (A - lambda_i BK) with a non-negative eigenvalue; a "
                "Riccati solution of lesson 02 may help")


@exercise("04.5", "the largest certified bound for constant delays", max_score=2)
def check_largest_uniform_bound(system: MultiAgentSystem, mu: ArrayLike, alpha: Any,
                                variant: str = "sound", structure: str = "kron",
                                within: float = 0.05) -> Mark:
    """Exercise 04.5: the largest uniform ``taubar_k = alpha`` Theorem 1 certifies for ``mu``.

    Full marks when ``alpha`` is certified and ``(1 + within) alpha`` is not; 1 point when
    ``alpha`` is certified and ``(1 + 4 within) alpha`` is not. The answer itself is never
    computed here beyond those checks.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> check_largest_uniform_bound(ex.system, ex.mu, 0.05).evidence["score"]
    0
    """
    if not 0 < within < 0.25:
        raise ValueError(f"within must lie in (0, 0.25); got {within}")
    m = lmi.validate_mu(system, mu)
    a = number(alpha, "uniform bound alpha")
    if a < 0:
        raise Hint("a delay bound is not negative")

    def certified(x: float) -> bool:
        return lmi.check(system, x, m, variant, structure).feasible

    if not certified(a):
        if a == 0:
            return Mark(0, "not even alpha = 0 is certified: read the hypothesis report")
        return Mark(0, f"alpha = {a:.4g} is not certified: go lower")
    if not certified((1 + within) * a):
        return Mark(2, f"alpha = {a:.4g} is certified and {1 + within:g} alpha is not.", a)
    if not certified((1 + 4 * within) * a):
        return Mark(1, f"alpha = {a:.4g} is certified, and so is {1 + within:g} alpha: close, "
                    "go a little higher")
    return Mark(0, f"alpha = {a:.4g} is certified, and so is {1 + 4 * within:g} alpha: go "
                "higher")
