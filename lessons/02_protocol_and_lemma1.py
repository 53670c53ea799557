# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 02 · The protocol, Kronecker products and Lemma 1
#
# Each agent $\dot x_i = A x_i + B u_i$ (eq. (3)) applies the same gain $K$ to the delayed
# differences it receives. This lesson writes the protocol agent by agent, checks that the
# Kronecker form of the global dynamics (eq. (6)) is the same thing, and follows Lemma 1
# from agent states $x$ to relative states $z$ (eq. (7)). Without delay, $z$ splits into
# modes $A - \lambda_i BK$, one per nonzero Laplacian eigenvalue: the first computed test
# of whether consensus is possible at all.

# %%
import numpy as np

import lessonlib as ll

system = ll.examples.paper().system  # A, B, K and the graph exactly as printed
rng = np.random.default_rng(0)

# %% [markdown]
# ## The protocol, and its sign
#
# `lessonlib` (and Theorem 1) use
#
# $$u_i(t) = K \sum_{j \in \mathcal N_i} a_{ij}\,\big(x_j(t-\tau_{ij}(t)) - x_i(t-\tau_{ij}(t))\big).$$
#
# **The paper's eq. (4) prints $(x_i - x_j)$ instead: it is this protocol with $K$ replaced
# by $-K$.** Theorem 1, the proof of Lemma 1 and "$A - BK$ Hurwitz" are written in the form
# above, so that is the one used everywhere in these lessons.
#
# Edge $k = (i, j)$ (Procedure 1) carries the delay $\tau_k(t) = \tau_{ij}(t)$, so agent $i$
# reads both $x_i$ and $x_j$ at $t - \tau_k(t)$. We give every edge its own random delayed
# states and compute the inputs agent by agent.

# %%
x = rng.standard_normal((system.N, system.n))                    # x_i(t), one row per agent
x_delayed = rng.standard_normal((system.r, system.N, system.n))  # x(t - tau_k), one per edge
u = ll.protocol.control_inputs(system, x_delayed)
u_printed = ll.protocol.control_inputs(system, x_delayed, printed_sign=True)
assert np.allclose(u_printed, -u)
assert np.allclose(u[0], 0)  # agent 1 listens to nobody
u

# %% [markdown]
# ## The global dynamics with Kronecker products
#
# Stack $x = \mathrm{col}(x_1, \dots, x_N)$. Then $I_N \otimes A$ applies $A$ to every agent
# and $L_k \otimes BK$ applies $BK$ along edge $k$ only, so
#
# $$\dot x(t) = (I_N \otimes A)\,x(t) - \sum_{k=1}^r (L_k \otimes BK)\,x(t - \tau_k(t))
# \qquad \text{(eq. (6), in the sign above)}.$$
#
# `system.global_system` holds $A_0 = I_N \otimes A$ and $A_k = -(L_k \otimes BK)$. The
# agent-by-agent right-hand side and the Kronecker one agree:

# %%
g = system.global_system
assert np.array_equal(g.A0, np.kron(np.eye(system.N), system.A))
for k in range(system.r):
    assert np.array_equal(g.Ak[k], -np.kron(system.edge_laplacians[k], system.BK))
by_agent = ll.protocol.agent_derivatives(system, x, x_delayed)
by_kron = g.rhs(x.ravel(), x_delayed.reshape(system.r, -1))
assert np.allclose(by_agent.ravel(), by_kron, atol=1e-12)

# %% [markdown]
# ## Lemma 1: relative states
#
# Measure every agent from agent 1: $z_i = x_1 - x_{i+1}$, $i = 1, \dots, N-1$, i.e.
# $z = (U \otimes I_n)\,x$ with $U = [\mathbf 1_{N-1}, -I_{N-1}]$ (eq. (23)). With
# $W = [\mathbf 0^T; -I_{N-1}]$, $UW = I_{N-1}$ and $\bar L_k = U L_k W$, Lemma 1 says that
#
# $$\dot z(t) = (I_{N-1} \otimes A)\,z(t) - \sum_{k=1}^r (\bar L_k \otimes BK)\,z(t - \tau_k(t))
# \qquad \text{(eq. (7))},$$
#
# and that consensus follows when this system is asymptotically stable.

# %%
U, W = system.U, system.W
print("U =\n", U, "\nW =\n", W)
assert np.array_equal(U @ W, np.eye(system.N - 1))
z = ll.lemma1.to_relative(x)
assert np.allclose(z, x[0] - x[1:])
assert np.allclose(z.ravel(), np.kron(U, np.eye(system.n)) @ x.ravel())
Lbar = system.reduced_laplacians
assert all(np.allclose(Lbar[k], U @ system.edge_laplacians[k] @ W) for k in range(system.r))
Lbar

# %% [markdown]
# **A step of the proof that needs a second look.** The Appendix writes
# $x = (W \otimes I_n)\,z$. That is true only when $x_1 = 0$: in general
# $W U x = x - \mathbf 1_N \otimes x_1$. The lemma survives because every $L_k$ has zero row
# sums, $L_k \mathbf 1 = 0$, so the missing $\mathbf 1 \otimes x_1$ never reaches the delayed
# terms, and $U$ removes it from $(I_N \otimes A)\,x$ too.

# %%
WUx = (np.kron(W @ U, np.eye(system.n)) @ x.ravel()).reshape(system.N, system.n)
assert not np.allclose(WUx, x)                   # x = (W kron I) z is false here ...
assert np.allclose(WUx, x - x[0])                # ... it drops 1 kron x_1
assert np.allclose(system.edge_laplacians @ np.ones(system.N), 0)  # L_k 1 = 0, every k
check = ll.lemma1.verify_lemma1(system, trials=5)
assert check.holds
print(f"Lemma 1 residual on {check.trials} random states: {check.residual:.1e}")

# %% [markdown]
# ## The eigenvalues of $\bar L = \sum_k \bar L_k$
#
# With $V = [\mathbf 1_N, W]$, $V^{-1} L V$ is block triangular with blocks $0$ and
# $\bar L$, so the eigenvalues of $\bar L$ are those of $L$ with one zero removed: here
# $(3 \pm \sqrt 5)/2$ (lesson 01).

# %%
lam = np.sort(np.linalg.eigvals(system.reduced_laplacian).real)
assert np.allclose(lam, [(3 - np.sqrt(5)) / 2, (3 + np.sqrt(5)) / 2])

# %% [markdown]
# ## Without delay: one mode per eigenvalue
#
# With every $\tau_k = 0$, eq. (7) is $\dot z = (I \otimes A - \bar L \otimes BK)\,z$. Writing
# $\bar L$ in its Jordan (here: diagonal) form splits it into $N - 1$ modes
# $\dot w_i = (A - \lambda_i BK)\,w_i$. **Consensus without delay holds exactly when every
# $A - \lambda_i BK$ is Hurwitz** (and the graph has a spanning tree).
#
# For the printed data, $A - \lambda BK = \begin{bmatrix} -2 + 2\lambda & 2 + \lambda/2 \\ -1
# & 1\end{bmatrix}$, with trace $2\lambda - 1$ and determinant $5\lambda/2$. A 2 x 2 matrix is
# Hurwitz iff its trace is negative and its determinant positive, so **the mode $\lambda$ is
# stable iff $0 < \lambda < 1/2$**. The slow mode $\lambda_1 \approx 0.38$ is; the fast one
# $\lambda_2 \approx 2.62$ is not. And $A - BK$ itself ($\lambda = 1$, trace $1$) is not
# Hurwitz, although the paper says it is.

# %%
modes = ll.lemma1.mode_decomposition(system)
assert modes.mismatch < 1e-10  # eig(I kron A - Lbar kron BK) = union of eig(A - lambda_i BK)
assert list(modes.abscissae < 0) == [bool(v < 0.5) for v in modes.laplacian_eigenvalues.real]
assert not modes.hurwitz
assert not ll.hypotheses.is_hurwitz(system.A - system.BK)[0]

# %%
for lam_i, ev in zip(modes.laplacian_eigenvalues.real, modes.mode_eigenvalues, strict=True):
    print(f"lambda = {lam_i:.4f}: eig(A - lambda BK) = {np.round(np.sort_complex(ev), 4)}")


# %% [markdown]
# So **the printed example does not reach consensus even without delay**, and no delay
# bound can be certified for it. The hypothesis report collects this and the other checks;
# lesson 05 takes the example apart, and `ll.examples` offers two readings that work.

# %%
report = ll.hypotheses.report(system)
assert not report["zero_delay_consensus"].holds
report

# %% [markdown]
# ## Move the gain
#
# Choose an example and a graph, and move the entries of $K$: the picture shows
# $\mathrm{eig}(A - \lambda_i BK)$ for each $\lambda_i$ (circles) and the eigenvalues of the
# whole $z$-system (crosses), which coincide. The report below follows.

# %%
demo = ll.teach.widgets.modes_demo()
demo

# %% [markdown]
# Driven from code: the printed gain fails; the "repaired gain" (an LQR gain scaled for the
# graph, `ll.examples.repaired()`, not the paper's) gives consensus without delay.

# %%
assert demo.verdict.holds is False
demo.set(example="repaired gain")
assert demo.verdict.holds
print(demo.status_text)

# %% [markdown]
# ## Exercises
#
# Replace each `None` and run the cell; the check gives a verdict and a hint. Worked
# solutions are in `solutions/`.
#
# **Exercise 1.** Three agents in the plane are at the positions below (one row each).
# Compute the relative states $z_i = x_1 - x_{i+1}$ (a 2 x 2 array, one row per $z_i$).

# %%
positions = np.array([[1.0, 2.0], [0.5, -1.0], [3.0, 0.0]])
my_z = None
ll.teach.exercises.check_relative_states(positions, my_z)

# %% [markdown]
# **Exercise 2.** For the paper's graph, compute $\bar L_k = U L_k W$ for $k = 1, 2, 3$ (an
# array of shape (3, 2, 2)). You may use `system.edge_laplacians` but not
# `system.reduced_laplacians`.

# %%
my_Lbar = None
ll.teach.exercises.check_reduced_laplacians(system.adjacency, my_Lbar)

# %% [markdown]
# **Exercise 3.** Keep the printed $A$, $B$ and graph, and find a gain $K$ (shape (1, 2))
# with which the agents reach consensus without delay. Hint: with $K = [k_1, k_2]$, compute
# the trace and the determinant of $A - \lambda BK$.

# %%
my_K = None
ll.teach.exercises.check_consensus_gain(system.A, system.B, system.adjacency, my_K)
