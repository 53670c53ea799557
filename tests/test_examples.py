import numpy as np

from lessonlib import examples, graphs


def test_printed_data():
    ex = examples.paper()
    s = ex.system
    np.testing.assert_array_equal(s.A, [[-2, 2], [-1, 1]])
    np.testing.assert_array_equal(s.B, [[1], [0]])
    np.testing.assert_array_equal(s.K, [[-2, -0.5]])
    np.testing.assert_array_equal(s.laplacian, [[0, 0, 0], [-1, 2, -1], [0, -1, 1]])
    assert ex.mu == (0.7, 0.8, 0.9)
    assert ex.claimed_taubar == (0.29, 0.18, 0.18)
    assert ex.sim_delays == (0.25, 0.16, 0.16)
    np.testing.assert_allclose(np.linalg.eigvals(s.A - s.BK), [0.5 + 1.5j, 0.5 - 1.5j])
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(s.A).real), [-1, 0], atol=1e-15)


def test_alternative_reading_flips_B_and_the_sign():
    s = examples.paper_alternative().system
    np.testing.assert_array_equal(s.B, [[0], [1]])
    np.testing.assert_array_equal(s.K, [[2, 0.5]])


def test_repaired_gain_is_scaled_lqr():
    s = examples.repaired().system
    # LQR for A, B, Q = I, R = 1 by the Hamiltonian matrix's stable invariant subspace
    A, B = s.A, s.B
    H = np.block([[A, -B @ B.T], [-np.eye(2), -A.T]])
    w, V = np.linalg.eig(H)
    stable = V[:, w.real < 0]
    X = np.real(stable[2:] @ np.linalg.inv(stable[:2]))
    lam_min = (3 - np.sqrt(5)) / 2
    np.testing.assert_allclose(s.K, (B.T @ X) / (2 * lam_min), rtol=1e-9)
    np.testing.assert_array_equal(s.adjacency, graphs.paper_graph())
