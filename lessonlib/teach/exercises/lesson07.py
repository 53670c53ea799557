"""Exercises of lesson 07 (closing the gap): Bessel's bounds, an order's price, a margin, rho."""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np

from ... import delays, examples, graphs
from ...beyond import floquet, hierarchy, margins
from ...dde import LinearDDE
from ...system import MultiAgentSystem
from ._template import cases_mark, close, exercise, outputs


class _Derivative:
    """``x'(u) = sum_j c_j u^j + a sin(w u)``: a smooth test function (one component)."""

    def __init__(self, coefficients: np.ndarray, a: float, w: float) -> None:
        self.c, self.a, self.w = coefficients, a, w

    def __call__(self, u: Any) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        return np.polynomial.polynomial.polyval(u, self.c) + self.a * np.sin(self.w * u)

    def __repr__(self) -> str:
        return "a random smooth x'(u)"


@cache
def _bound_cases() -> tuple[tuple, ...]:
    rng = np.random.default_rng(71)
    return tuple((_Derivative(rng.standard_normal(int(rng.integers(1, 5))),
                              float(rng.normal()), float(rng.uniform(1, 9))),
                  float(rng.uniform(0.2, 3.0)), int(rng.integers(0, 5))) for _ in range(8))


def _bounds(derivative: Any, h: float, N: int) -> np.ndarray:
    return hierarchy.bessel_legendre_bounds(derivative, h, N)[1]


@exercise("07.1", "the Bessel-Legendre bounds", max_score=2, value=False)
def check_bessel_legendre_bounds(bounds: Any) -> list:
    """``bounds(derivative, h, N)``, the Bessel-Legendre bounds of orders ``0..N``: eight cases.

    Examples
    --------
    >>> check_bessel_legendre_bounds(lambda dx, h, N: [0.0] * (N + 1)).status
    'not yet'
    """
    return outputs(bounds, "bounds(derivative, h, N)", _bound_cases(),
                   replaces=[hierarchy.bessel_legendre_bounds])


check_bessel_legendre_bounds.scores(lambda data: cases_mark(
    data, _bound_cases(), _bounds, 2, "random functions, windows and orders", {
        "those are the squares Omega_j^2 / h without the weights 2j + 1":
            lambda dx, h, N: np.cumsum(np.diff(_bounds(dx, h, N), prepend=0.0)
                                       / (2 * np.arange(N + 1) + 1)),
        "each bound is the sum of the terms of orders 0..j, not the term of order j alone":
            lambda dx, h, N: np.diff(_bounds(dx, h, N), prepend=0.0)}))


@cache
def _size_cases() -> tuple[tuple, ...]:
    rng, out = np.random.default_rng(72), []
    for _ in range(8):
        agents = int(rng.integers(2, 6))
        adjacency = graphs.random_digraph(agents, 0.5, seed=int(rng.integers(1000)))
        out.append((int(rng.integers(0, 5)), len(graphs.procedure1_edges(adjacency)),
                    (agents - 1) * int(rng.integers(1, 4))))
    return tuple(out)


def _unknowns(N: int, r: int, d: int) -> int:
    """Count the unknowns of the model: a system of d + 1 scalar agents with r edges."""
    edges = [(i, j) for i in range(d + 1) for j in range(d + 1) if i != j][:r]
    system = MultiAgentSystem(np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)),
                              graphs.from_edges(edges, d + 1))
    return hierarchy.Legendre(N).sizes(system, "full")[1]


@exercise("07.2", "the price of an order", max_score=2, value=False)
def check_unknowns(unknowns: Any) -> list:
    """``unknowns(N, r, d)``, the scalar unknowns of the order-N LMI (full): eight random sizes.

    Examples
    --------
    >>> check_unknowns(lambda N, r, d: 0).status
    'not yet'
    """
    return outputs(unknowns, "unknowns(N, r, d)", _size_cases(),
                   replaces=[hierarchy.Legendre.sizes])


def _sym(m: int) -> int:
    return m * (m + 1) // 2


check_unknowns.scores(lambda data: cases_mark(
    data, _size_cases(), _unknowns, 2, "random orders and sizes", {
        "that counts every entry of the symmetric matrices, not each pair once":
            lambda N, r, d: ((1 + r * N) * d) ** 2 + 2 * r * d * d,
        "P acts on zeta, which holds z and N moments per edge, not N moments in all":
            lambda N, r, d: _sym((1 + N) * d) + 2 * r * _sym(d),
        "each edge has an S_k and an R_k besides P":
            lambda N, r, d: _sym((1 + r * N) * d)}, same=lambda a, b: close(a, b, 0.0)))


@cache
def _margin_cases() -> tuple[tuple, ...]:
    rng, out = np.random.default_rng(73), []
    while len(out) < 8:
        n = int(rng.integers(2, 4))
        A, B = rng.standard_normal((n, n)), rng.standard_normal((n, 1))
        lam_min = float(rng.uniform(0.3, 1.0))
        K = examples.lqr_consensus_gain(A, B, lam_min)
        lam = lam_min * float(rng.uniform(1.0, 4.0))
        if np.linalg.eigvals(A - lam * B @ K).real.max() < -1e-3 and \
                _reference(A, B, K, lam).kind == "crosses":
            out.append((A, B, K, lam))
    return tuple(out)


def _reference(A: np.ndarray, B: np.ndarray, K: np.ndarray, lam: float) -> margins.DelayMargin:
    """Return the exact margin of ``x' = A x - lam B K x(t - tau)`` (agent 2 follows 1)."""
    return margins.uniform_delay_margin(MultiAgentSystem(A, B, K, [[0.0, 0.0], [lam, 0.0]]))


@exercise("07.3", "a mode's delay margin by the Nyquist argument", max_score=2, value=False)
def check_mode_margin(margin: Any) -> list:
    """``margin(A, B, K, lam)``, the delay margin of one mode: eight random modes, to 1e-4.

    Examples
    --------
    >>> check_mode_margin(lambda A, B, K, lam: 1.0).status
    'not yet'
    """
    return outputs(margin, "margin(A, B, K, lam)", _margin_cases(),
                   replaces=[margins.uniform_delay_margin, margins.delay_margin])


check_mode_margin.scores(lambda data: cases_mark(
    data, _margin_cases(), lambda *c: float(_reference(*c)), 2, "random modes", {
        "that is the phase margin in radians: the delay is the phase margin divided by the "
        "crossover frequency": lambda *c: float(_reference(*c)) * _reference(*c).omega,
        "that is in degrees; the phase must be in radians":
            lambda *c: np.degrees(float(_reference(*c)))}, same=lambda a, b: close(a, b, 1e-4)))


@cache
def _multiplier_cases() -> tuple[tuple, ...]:
    """Six delays whose multipliers differ by 5 % or more: no one guess fits two of them."""
    rng, out, rhos = np.random.default_rng(74), [], []
    kinds = ("sawtooth", "sinusoid", "sawtooth", "constant", "sawtooth", "sinusoid")
    while len(out) < len(kinds):
        kind = kinds[len(out)]
        a, T = float(rng.uniform(0.6, 1.2)), float(rng.uniform(1.5, 4.0))
        high = float(rng.uniform(1.0, 1.7)) / a
        if kind == "sawtooth":
            low = float(rng.uniform(0.0, 0.5)) * high
            slope = min(0.99, 1.2 * (high - low) / T)
            tau = floquet.sawtooth(low, high, slope, T, float(rng.uniform(0, 1)))
        elif kind == "sinusoid":
            tau = delays.Sinusoidal(0.7 * high, 0.3 * high, 1 / T, float(rng.uniform(0, 6)))
        else:
            tau = delays.Constant(high)
        rho = _multiplier(a, tau, T)
        if all(abs(rho - other) > 0.05 * max(1.0, other) for other in rhos):
            out.append((a, tau, T))
            rhos.append(rho)
    return tuple(out)


def _multiplier(a: float, tau: delays.Profile, T: float) -> float:
    return floquet.floquet(LinearDDE([[0.0]], [[[-a]]]), [tau], T).rho


@exercise("07.4", "the Floquet multiplier of a periodic delay", max_score=2, value=False)
def check_multiplier(rho: Any) -> list:
    """``rho(a, tau, T)``: one period's growth of ``x' = -a x(t - tau(t))``, six delays, to 1 %.

    Examples
    --------
    >>> check_multiplier(lambda a, tau, T: 1.0).status
    'not yet'
    """
    return outputs(rho, "rho(a, tau, T)", _multiplier_cases(),
                   replaces=[floquet.floquet, floquet._screen, floquet.destabilize])


check_multiplier.scores(lambda data: cases_mark(
    data, _multiplier_cases(), _multiplier, 2, "periodic delays", {
        "that is the growth rate log(rho) / T, not the multiplier rho":
            lambda *c: np.log(_multiplier(*c)) / c[2],
        "that is the growth per unit time rho^(1/T), not per period":
            lambda *c: _multiplier(*c) ** (1 / c[2])}, same=lambda a, b: close(a, b, 1e-2)))
