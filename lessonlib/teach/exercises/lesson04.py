"""Exercises of lesson 04 (Theorem 1): derivations checked on numbers, and pieces of the LMI."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import delays, examples, inequalities, lemma1, theorem1
from ...system import MultiAgentSystem
from ._template import Hint, Mark, close, exercise, matrix, outputs


def _integral(z: inequalities.VectorFunction, a: float, b: float, Q: np.ndarray) -> float:
    """``int_a^b z(s)^T Q z(s) ds`` by 64-point Gauss-Legendre (z is smooth)."""
    x, w = np.polynomial.legendre.leggauss(64)
    values = z(0.5 * (b - a) * x + 0.5 * (a + b))
    return 0.5 * (b - a) * float(w @ np.einsum("ij,jk,ik->i", values, Q, values))


def _v2_cases() -> list[tuple]:
    """Six (z_now, z_delayed, rate, Q, reference d/dt) with time-varying delays."""
    rng, out = np.random.default_rng(41), []
    for trial in range(6):
        n = int(rng.integers(1, 4))
        z, Q = inequalities.random_function("trigonometric", n=n, seed=trial), \
            inequalities.random_spd(n, seed=trial)
        top = float(rng.uniform(0.2, 1.0))
        tau = delays.Sinusoidal(0.75 * top, 0.25 * top, float(rng.uniform(0.2, 1.0)),
                                float(rng.uniform(0, 6)))
        t, h = float(rng.uniform(1.0, 3.0)), 1e-4
        ref = (_integral(z, t + h - float(tau(t + h)), t + h, Q)
               - _integral(z, t - h - float(tau(t - h)), t - h, Q)) / (2 * h)
        out.append((z(t), z(t - float(tau(t))), float(tau.derivative(t)), Q, ref))
    return out


@exercise("04.1", "the derivative of V_2", max_score=2, value=False)
def check_derivative_of_V2(dV2: Any) -> list:
    """``dV2(z_now, z_delayed, tau_rate, Q)``, d/dt of a V_2 term: six cases, time-varying delays.

    Examples
    --------
    >>> check_derivative_of_V2(lambda z, zd, rate, Q: z @ Q @ z).status
    'not yet'
    """
    return outputs(dV2, "function dV2(z_now, z_delayed, tau_rate, Q)",
                   [case[:4] for case in _v2_cases()])


@check_derivative_of_V2.scores
def _score_v2(data: list) -> Mark:
    cases = _v2_cases()
    if all(close(g, c[-1]) for g, c in zip(data, cases, strict=True)):
        return Mark(2, "it matches a finite difference of V_2 in 6 cases with time-varying "
                    "delays.")
    if all(close(g, z @ Q @ z - zd @ Q @ zd, 1e-9) for g, (z, zd, _, Q, _) in
           zip(data, cases, strict=True)):
        return Mark(0, "wrong: the Leibniz rule without the chain rule; the lower limit "
                    "t - tau(t) moves at the rate 1 - tau'(t)")
    return Mark(0, "wrong: it does not match a finite difference of V_2; differentiate "
                "int_{a(t)}^{t} g(s) ds with the Leibniz rule, a(t) = t - tau(t)")


def _window_cases() -> list[tuple]:
    """Nine (z_far, z_near, S) from smooth functions, taubar_k > taubar_j."""
    rng, out = np.random.default_rng(42), []
    for trial in range(9):
        n = int(rng.integers(1, 4))
        z = inequalities.random_function(("trigonometric", "damped oscillation",
                                          "polynomial")[trial % 3], n=n, seed=trial)
        t = float(rng.uniform(0.0, 1.0))
        far, near = sorted(rng.uniform(0.05, 1.5, 2))[::-1]
        out.append((z(t - far), z(t - near), inequalities.random_spd(n, seed=50 + trial)))
    return out


@exercise("04.2", "Lemma 2 on the V_4 term as it stands", max_score=2, value=False)
def check_jensen_on_V4(bound: Any) -> list:
    """Lemma 2's ``bound(z_far, z_near, S)`` for the V_4 window as it stands: nine random cases.

    Examples
    --------
    >>> check_jensen_on_V4(lambda zf, zn, S: 0.0).evidence["score"]  # true, not Lemma 2's
    0
    """
    return outputs(bound, "function bound(z_far, z_near, S)", _window_cases())


@check_jensen_on_V4.scores
def _score_jensen(data: list) -> Mark:
    if all(close(g, -(zn - zf) @ S @ (zn - zf), 1e-9) for g, (zf, zn, S) in
           zip(data, _window_cases(), strict=True)):
        return Mark(2, "Lemma 2 on the window as it stands: the S_kj terms couple "
                    "z(t - taubar_k) and z(t - taubar_j).")
    return Mark(0, "wrong: not Lemma 2's quadratic form in the two end points of the window "
                "[t - taubar_k, t - taubar_j]")


def _schur_cases() -> list[tuple]:
    rng, out = np.random.default_rng(43), []
    for trial in range(5):
        d, size = int(rng.integers(2, 4)), int(rng.integers(4, 7))
        Pi = rng.standard_normal((size, size))
        out.append((Pi + Pi.T, rng.standard_normal((d, size)),
                    inequalities.random_spd(d, seed=trial)))
    return out


@exercise("04.3", "the Schur complement", max_score=1, value=False)
def check_schur_complement(schur: Any) -> list:
    """``schur(Pi, xi, Gamma)``, the Schur complement of ``-Gamma`` in (8): five random cases.

    Examples
    --------
    >>> check_schur_complement(lambda Pi, xi, G: Pi).status
    'not yet'
    """
    return outputs(schur, "function schur(Pi, xi, Gamma)", _schur_cases())


@check_schur_complement.scores
def _score_schur(data: list) -> Mark:
    for got, (Pi, xi, G) in zip(data, _schur_cases(), strict=True):
        if close(got, Pi - xi.T @ G @ xi, 1e-9):
            return Mark(0, "wrong: a sign; the block D = -Gamma has D^{-1} = -Gamma^{-1}")
        if not close(got, Pi + xi.T @ G @ xi, 1e-9):
            return Mark(0, "wrong: write LMI (8) as [[Pi, C^T], [C, D]] and name C and D first")
    return Mark(1, "the Schur complement of -Gamma, on 5 random matrices.")


@exercise("04.4", "a common Lyapunov matrix", max_score=2)
def check_common_lyapunov(P: Any) -> list:
    """Check a common Lyapunov matrix ``P`` of the repaired example's modes: a point per mode.

    Examples
    --------
    >>> check_common_lyapunov([[1.0, 0.0], [0.0, -1.0]]).status
    'not yet'
    """
    Pm = np.asarray(matrix(P, (2, 2), "P (shape (2, 2))"))
    if not close(Pm, Pm.T, 1e-12):
        raise Hint("P must be symmetric")
    return Pm.tolist()


@check_common_lyapunov.scores
def _score_lyapunov(data: list) -> Mark:
    Pm, s = np.array(data), examples.repaired().system
    if np.linalg.eigvalsh(Pm).min() <= 0:
        return Mark(0, "wrong: P must be positive definite")
    scale = max(1.0, float(np.abs(Pm).max()) * (1 + float(np.abs(s.A).max() + np.abs(s.BK).max())))
    lam = lemma1.modes(s).laplacian_eigenvalues.real
    good = sum(float(np.linalg.eigvalsh((s.A - li * s.BK).T @ Pm + Pm @ (s.A - li * s.BK)).max())
               < -1e-9 * scale for li in lam)
    if good == len(lam):
        return Mark(2, "one P decreases w^T P w along every mode: what I kron P needs.")
    return Mark(2 * good // len(lam), f"{len(lam) - good} of {len(lam)} modes do not decrease "
                "w^T P w; a Riccati solution of lesson 02 may help")


def _systems() -> list[tuple]:
    """Four random systems: (system, certificate, taubar, R stack, S dict)."""
    rng, out = np.random.default_rng(45), []
    for seed in range(4):
        N, n = int(rng.integers(2, 5)), int(rng.integers(1, 3))
        adj = (rng.random((N, N)) < 0.6) * rng.uniform(0.5, 2, (N, N)) + np.eye(N, k=-1)
        np.fill_diagonal(adj, 0)
        s = MultiAgentSystem(rng.standard_normal((n, n)), np.eye(n), rng.standard_normal((n, n)),
                             adj)
        names = ["P", *(f"{L}{k + 1}" for L in "QR" for k in range(s.r)),
                 *(f"S{k + 1}{j + 1}" for k, j in theorem1.pairs(s.r))]
        cert = {nm: inequalities.random_spd(n, seed=seed * 50 + i) for i, nm in enumerate(names)}
        big = {nm: np.kron(np.eye(N - 1), X) for nm, X in cert.items()}
        out.append((s, cert, rng.uniform(0, 1, s.r), [big[f"R{k + 1}"] for k in range(s.r)],
                    {(k, j): big[f"S{k + 1}{j + 1}"] for k, j in theorem1.pairs(s.r)}))
    return out


@exercise("04.5", "xi and Gamma, eqs. (9) and (10)", max_score=2, value=False)
def check_xi_and_gamma(xi_matrix: Any, gamma_matrix: Any) -> dict:
    """``xi_matrix(A0, Ak)``, ``gamma_matrix(R, S, taubar)`` on 4 random systems: a point each.

    Examples
    --------
    >>> check_xi_and_gamma(lambda A0, Ak: np.hstack([A0, *Ak]), lambda R, S, tb: sum(R)).status
    'not yet'
    """
    cases = _systems()
    return {"xi": outputs(xi_matrix, "xi_matrix(A0, Ak)", [
                (s.relative_system.A0, s.relative_system.Ak) for s, *_ in cases]),
            "Gamma": outputs(gamma_matrix, "gamma_matrix(R, S, taubar)", [
                (R, S, tb) for _, _, tb, R, S in cases])}


@check_xi_and_gamma.scores
def _score_xi_gamma(data: dict) -> Mark:
    want = [theorem1.blocks(s, cert, tb, 0.5) for s, cert, tb, _, _ in _systems()]
    ok = {"xi": all(close(g, b.xi, 1e-9) for g, b in zip(data["xi"], want, strict=True)),
          "Gamma": all(close(g, b.Gamma, 1e-9) for g, b in zip(data["Gamma"], want, strict=True))}
    if all(ok.values()):
        return Mark(2, "both agree with the numpy transcription on 4 random systems.")
    wrong = " and ".join(name for name, good in ok.items() if not good)
    return Mark(sum(ok.values()), f"wrong: {wrong} disagree(s) with eqs. (9)-(10) on random "
                "systems (remember the zero blocks of z(t - taubar_k) in xi)")
