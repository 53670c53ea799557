"""The margin SDP layer against problems with known optimal margins."""

import numpy as np
import pytest

from lessonlib.sdp import MarginSDP, kron_identity_map, smat, svec


def test_svec_round_trip_and_inner_product():
    rng = np.random.default_rng(0)
    X = rng.standard_normal((4, 4))
    X = X + X.T
    Y = rng.standard_normal((4, 4))
    Y = Y + Y.T
    np.testing.assert_allclose(smat(svec(X), 4), X)
    np.testing.assert_allclose(svec(X) @ svec(Y), np.trace(X @ Y))  # isometry


def test_kron_identity_map():
    X = np.arange(9.0).reshape(3, 3)
    E = kron_identity_map(2, 3)
    np.testing.assert_array_equal(E @ X.ravel(order="F"), np.kron(np.eye(2), X).ravel(order="F"))


def test_lyapunov_margin_closed_form():
    # A = -a I: F(P) = 2a P; max t with P >= tI, 2a P >= tI, trace P = 1
    # is reached at P = I/n with t = min(1, 2a)/n
    for a, n in [(0.1, 2), (3.0, 3)]:
        sdp = MarginSDP()
        P = sdp.variable("P", n)
        lmi = sdp.block_lmi("lyap", [n])
        A = -a * np.eye(n)
        lmi.add(0, 0, P, -A.T, np.eye(n))
        lmi.add(0, 0, P, -np.eye(n), A)
        sol = sdp.solve()
        assert sol.ok
        assert sol.margin == pytest.approx(min(1.0, 2 * a) / n, rel=1e-6)


def test_unstable_lyapunov_has_negative_margin():
    sdp = MarginSDP()
    P = sdp.variable("P", 2)
    lmi = sdp.block_lmi("lyap", [2])
    A = np.array([[0.1, 1.0], [0.0, -1.0]])
    lmi.add(0, 0, P, -A.T, np.eye(2))
    lmi.add(0, 0, P, -np.eye(2), A)
    assert sdp.solve().margin < 0


def test_normalisation_scales_the_margin():
    margins = []
    for c in (1.0, 5.0):
        sdp = MarginSDP(normalisation=c)
        P = sdp.variable("P", 2)
        lmi = sdp.block_lmi("lyap", [2])
        A = np.array([[-1.0, 3.0], [0.0, -2.0]])
        lmi.add(0, 0, P, -A.T, np.eye(2))
        lmi.add(0, 0, P, -np.eye(2), A)
        margins.append(sdp.solve().margin)
    assert margins[1] == pytest.approx(5 * margins[0], rel=1e-6)


def test_block_assembly_and_tagged_parts_against_dense():
    rng = np.random.default_rng(3)
    sdp = MarginSDP()
    X = sdp.variable("X", 2, copies=3)
    Y = sdp.variable("Y", 6)
    lmi = sdp.block_lmi("blocks", [6, 6])
    L1, R1 = rng.standard_normal((6, 6)), rng.standard_normal((6, 6))
    lmi.add(0, 1, X, L1, R1)
    lmi.add(1, 1, Y, np.eye(6), np.eye(6), -2.0)
    G = rng.standard_normal((6, 12))
    lmi.add(0, 0, X, G.T, G, tag="g")  # spans both blocks
    lmi.add(1, 1, Y, np.eye(6), np.eye(6), tag="h")
    lmi.add(0, 1, X, np.eye(6), np.eye(6), tag="h")
    Xv = rng.standard_normal((2, 2))
    Xv = Xv + Xv.T
    Yv = rng.standard_normal((6, 6))
    Yv = Yv + Yv.T
    w = {"g": {"X": 0.7}, "h": {"Y": 3.0, "X": -0.5}}
    F = sdp.evaluate(lmi, {"X": Xv, "Y": Yv}, weights=w)
    Xb = np.kron(np.eye(3), Xv)
    expect = 0.7 * G.T @ Xb @ G
    expect[:6, 6:] += L1 @ Xb @ R1 - 0.5 * Xb
    expect[6:, :6] += (L1 @ Xb @ R1 - 0.5 * Xb).T
    expect[6:, 6:] += (-2 + 3.0) * Yv
    np.testing.assert_allclose(F, expect, atol=1e-12)
    assert lmi.tags == {"g", "h"}


def test_solve_uses_the_weights():
    # F(P) = w * P with P 2 x 2: margin t = min(1, w) / 2 at P = I / 2
    sdp = MarginSDP()
    P = sdp.variable("P", 2)
    lmi = sdp.block_lmi("weighted", [2])
    lmi.add(0, 0, P, np.eye(2), np.eye(2), tag="w")
    for w in (0.2, 0.5, 3.0):
        assert sdp.solve({"w": {"P": w}}).margin == pytest.approx(min(1.0, w) / 2, rel=1e-6)


def test_bad_term_shape():
    sdp = MarginSDP()
    X = sdp.variable("X", 2)
    lmi = sdp.block_lmi("b", [2])
    with pytest.raises(ValueError, match="do not fit"):
        lmi.add(0, 0, X, np.eye(3), np.eye(2))
    with pytest.raises(ValueError, match="already exists"):
        sdp.variable("X", 2)
    with pytest.raises(ValueError, match="normalisation"):
        MarginSDP(normalisation=0)
