r"""A certificate of Theorem 1 checked in exact rational arithmetic: no rounding left to argue.

:func:`lessonlib.lmi.check` accepts a certificate when numpy's eigenvalues clear a margin; a
margin of 1e-8 (lesson 06) rests on rounding. Here every float is read as the rational it is
(``Fraction(x)`` is exact: a float is a dyadic rational), eq. (7)'s ``A0, A_k`` are formed from
``A, B, K`` and the edge weights in rationals, ``Pi + xi^T Gamma xi`` (eqs. (9)-(12), (20)) is
assembled in :class:`fractions.Fraction`, and each matrix is decided by Sylvester's criterion:
``M > 0`` exactly when every pivot of ``M = L D L^T`` is positive.
"""

from __future__ import annotations

from fractions import Fraction
from itertools import groupby
from typing import Any

import numpy as np

from . import theorem1
from ._format import num
from ._validate import as_system
from .verdict import Verdict


def pivots(M: Any) -> list[Fraction]:
    """Return the pivots ``D`` of a symmetric ``M = L D L^T`` in exact arithmetic, to a zero one.

    Entries are exact rationals (ints, Fractions, floats read exactly); pivot ``k`` is the
    ratio of the leading minors of orders ``k`` and ``k - 1``, so ``M > 0`` exactly when all
    are positive, and with no zero pivot their signs are ``M``'s inertia (Sylvester's law).

    Examples
    --------
    >>> from fractions import Fraction
    >>> pivots([[Fraction(1, i + j + 1) for j in range(3)] for i in range(3)])  # Hilbert
    [Fraction(1, 1), Fraction(1, 12), Fraction(1, 180)]
    """
    M = np.asarray(M, dtype=object)
    if M.ndim != 2 or M.shape[0] != M.shape[1] or np.any(M != M.T):
        raise ValueError(f"M must be a symmetric square matrix; got shape {M.shape}")
    A = [[Fraction(x) for x in row] for row in M]
    out: list[Fraction] = []
    for k, row_k in enumerate(A):
        out.append(p := row_k[k])
        if p == 0:
            break
        for i in range(k + 1, len(A)):  # the upper triangle is all that is needed
            if f := row_k[i] / p:
                A[i][i:] = [a - f * b for a, b in zip(A[i][i:], row_k[i:], strict=True)]
    return out


def _rational(M: Any) -> np.ndarray:
    return np.vectorize(Fraction, otypes=[object])(np.asarray(M, dtype=float))


def relative_system(system: Any) -> tuple[np.ndarray, list[np.ndarray]]:
    """Return eq. (7)'s ``A0 = I kron A``, ``A_k = -(Lbar_k kron BK)`` in exact rationals.

    Examples
    --------
    >>> from lessonlib import examples
    >>> A0, Ak = relative_system(examples.paper())  # the first row of -(Lbar_1 kron BK)
    >>> A0.shape, len(Ak), Ak[0][0, :2].tolist()
    ((4, 4), 3, [Fraction(2, 1), Fraction(1, 2)])
    """
    system = as_system(system)
    BK = _rational(system.B) @ _rational(system.K)
    Lbar = [L[1:, 1:] - L[:1, 1:] for L in map(_rational, system.edge_laplacians)]  # Lemma 1
    return (np.kron(_rational(np.eye(system.N - 1)), _rational(system.A)),
            [-np.kron(Lb, BK) for Lb in Lbar])


def _compact_lmi(system, X: dict[str, np.ndarray], taubar: list[Fraction],
                 mu: list[Fraction], variant: str) -> np.ndarray:
    """``Pi + xi^T Gamma xi`` (eq. (20)): :func:`lessonlib.theorem1.blocks` in Fractions."""
    r, d = system.r, (system.N - 1) * system.n
    A0, Ak = relative_system(system)
    zero, copies = _rational(np.zeros((d, d))), _rational(np.eye(system.N - 1))
    X = {name: M if len(M) == d else np.kron(copies, M) for name, M in X.items()}
    Pi = [[zero] * (2 * r + 1) for _ in range(2 * r + 1)]

    def add(p: int, q: int, M: np.ndarray) -> None:
        Pi[p][q] = Pi[p][q] + M
        if p != q:
            Pi[q][p] = Pi[q][p] + M.T

    P, Q, R = X["P"], [X[f"Q{k + 1}"] for k in range(r)], [X[f"R{k + 1}"] for k in range(r)]
    add(0, 0, A0.T @ P + P @ A0 + sum(Q[k] - R[k] for k in range(r)))        # Pi_11, eq. (12)
    for k in range(r):
        tau, bar = 2 * k + 1, 2 * k + 2
        add(0, tau, R[k] + P @ Ak[k])
        add(tau, tau, -(1 - mu[k]) * Q[k] - 2 * R[k])
        add(tau, bar, R[k])
        add(bar, bar, -R[k])
    S = {(k, j): X[f"S{k + 1}{j + 1}"] for k, j in theorem1.pairs(r)}
    for (k, j), M in S.items():                     # V_4: as printed, or as it stands (E6)
        p, q = (2 * k + 1, 2 * j + 1) if variant == "paper" else (2 * k + 2, 2 * j + 2)
        add(p, p, -M)
        add(q, q, -M)
        add(p, q, M)
    xi = np.hstack([A0, *(np.hstack([Ak[k], zero]) for k in range(r))])            # eq. (10)
    Gamma = zero + sum(taubar[k] ** 2 * R[k] for k in range(r)) + sum(
        (taubar[k] - taubar[j]) ** 2 * M for (k, j), M in S.items())               # eq. (9)
    return np.block(Pi) + xi.T @ Gamma @ xi


def verify_exactly(result: Any) -> Verdict:
    r"""Decide in exact rational arithmetic whether a certificate of Theorem 1 holds.

    ``result`` is a feasible answer of :func:`lessonlib.lmi.check` for Theorem 1 (``"paper"``
    or ``"sound"``). Its matrices (the solver's floats, read exactly: what is proved is what
    numpy checked; ``(X + X^T)/2`` if not exactly symmetric), the system's data and
    ``taubar``, ``mu`` are rationals; ``Pi + xi^T Gamma xi < 0`` (eq. (20), equivalent to (8))
    and ``P, Q_k, R_k, S_kj > 0`` (what ``check`` asks) are each decided by :func:`pivots`.
    ``evidence["pivots"]`` gives, per matrix asked to be positive definite, its size, the
    first pivot that is not positive (None: none) and the smallest (a float, to read).
    Measured (``benchmarks/exact.py``): 0.3 s for lesson 06's 36 x 36 LMI, 0.5 s for a
    44 x 44 one, 0.1 s for the repaired example's 28 x 28 (``I kron X``).

    Examples
    --------
    >>> from lessonlib import examples, lmi
    >>> ex = examples.repaired()
    >>> verdict = verify_exactly(lmi.check(ex, 0.1, ex.mu))
    >>> bool(verdict), verdict.evidence["failed"], verdict.evidence["pivots"]["P"][:2]
    (True, [], (2, None))
    >>> print(verdict)  # doctest: +NORMALIZE_WHITESPACE
    the sound/kron LMI: ✔ holds in exact arithmetic: every pivot of -(Pi + xi^T Gamma xi) is
    positive (28 pivots) and P, Q1..Q3, R1..R3, S12..S23 > 0 (every pivot positive), for
    taubar = [0.1, 0.1, 0.1], mu = [0.7, 0.8, 0.9]
    """
    form, system = getattr(result, "form", None), getattr(result, "system", None)
    if not isinstance(form, str) or system is None:
        raise ValueError(f"verify_exactly takes an answer of lessonlib.lmi.check; got "
                         f"{type(result).__name__}")
    if (variant := form.split("/")[0]) not in theorem1.VARIANTS:
        raise ValueError(f"verify_exactly checks Theorem 1's forms {theorem1.VARIANTS}; got "
                         f"the form {form}")
    if not result.feasible or result.certificate is None:
        raise ValueError(f"the check is not feasible ({result.status}): no certificate to "
                         f"verify")
    theorem1._certificate_matrices(system, result.certificate)  # names, shapes, symmetry
    X = {name: (_rational(M) + _rational(M).T) / 2 for name, M in result.certificate.items()}
    taubar, mu = ([Fraction(x) for x in v] for v in (result.taubar, result.mu))
    tests = {}
    for name, M in [("-(Pi + xi^T Gamma xi)", -_compact_lmi(system, X, taubar, mu, variant)),
                    *X.items()]:
        D = pivots(M)
        tests[name] = (len(M), next((i + 1 for i, p in enumerate(D) if p <= 0), None),
                       float(min(D)))
    failed = [name for name, (_, bad, _) in tests.items() if bad is not None]
    (lmi_name, n), *_ = ((k, v[0]) for k, v in tests.items())
    groups = [list(g) for _, g in groupby(list(tests)[1:], key=lambda s: s[0])]
    names = ", ".join(g[0] if len(g) == 1 else f"{g[0]}..{g[-1]}" for g in groups)
    sentence = (f"every pivot of {lmi_name} is positive ({n} pivots) and {names} > 0 (every "
                "pivot positive)") if not failed else "not definite: " + "; ".join(
        f"{k} (pivot {tests[k][1]} of {tests[k][0]} is {num(tests[k][2], 3)})" for k in failed)
    sentence += (f", for taubar = [{', '.join(num(t) for t in result.taubar)}], mu = "
                 f"[{', '.join(num(m) for m in result.mu)}]")
    return Verdict("holds in exact arithmetic" if not failed else "fails in exact arithmetic",
                   not failed, sentence, {"pivots": tests, "failed": failed, "form": form,
                                          "taubar": result.taubar, "mu": result.mu},
                   proven=variant != "paper", subject=f"the {form} LMI")
