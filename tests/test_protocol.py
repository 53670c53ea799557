"""The protocol agent by agent against the Kronecker form of eq. (7), in both sign readings."""

import numpy as np
import oracles
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from property_budget import cases

from lessonlib import examples, protocol
from tests.test_lemma1 import random_system


@given(st.integers(2, 6), st.integers(1, 3), st.integers(1, 2), st.integers(0, 10_000))
@settings(max_examples=cases(50), deadline=None)
def test_agent_by_agent_equals_the_kronecker_form(N, n, m, seed):
    s = random_system(N, n, m, seed)
    rng = np.random.default_rng(seed)
    x = rng.standard_normal((s.N, s.n))
    xd = rng.standard_normal((s.r, s.N, s.n))
    mine = oracles.agent_derivatives(s, x, xd)
    kron_form = s.global_system.rhs(x.ravel(), xd.reshape(s.r, -1)).reshape(s.N, s.n)
    np.testing.assert_allclose(mine, kron_form, atol=1e-12 * max(1.0, np.abs(kron_form).max()))
    # the printed protocol u_i = K sum a_ij (x_i - x_j) is lessonlib's with K -> -K
    printed = oracles.agent_derivatives(s, x, xd, printed_sign=True)
    flipped = s.replace(K=-s.K).global_system.rhs(x.ravel(), xd.reshape(s.r, -1))
    np.testing.assert_allclose(printed.ravel(), flipped,
                               atol=1e-12 * max(1.0, np.abs(flipped).max()))


def test_inputs_of_the_paper_example_by_hand():
    s = examples.paper().system  # agent 2 listens to 1 and 3, agent 3 listens to 2
    xd = np.zeros((3, 3, 2))
    xd[0, 0] = [1.0, 0.0]  # what agent 2 receives from agent 1 over edge k = 1
    u = protocol.control_inputs(s, xd)
    # u_2 = K (x_1 - x_2) = [-2, -0.5] . [1, 0] = -2; agents 1 and 3 get nothing
    np.testing.assert_allclose(u, [[0.0], [-2.0], [0.0]])


def test_bad_shapes():
    s = examples.paper().system
    with pytest.raises(ValueError, match=r"shape \(r, N, n\) = \(3, 3, 2\)"):
        protocol.control_inputs(s, np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"shape \(N, n\) = \(3, 2\)"):
        oracles.agent_derivatives(s, np.zeros(6), np.zeros((3, 3, 2)))
