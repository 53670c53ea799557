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
# | | |
# |---|---|
# | **You will** | write the protocol agent by agent and in Kronecker form, eq. (6), with the course's sign; follow Lemma 1 from agent states $x$ to relative states $z$, eq. (7), and see which step of its proof needs repair; split the delay-free $z$-system into modes $A - \lambda_i BK$; derive why the LQR gain scaled by $1/(2\lambda_{\min})$ works for every mode |
# | **You need** | lessons 00–01; the Kronecker product and its mixed-product rule $(A\otimes B)(C\otimes D) = AC\otimes BD$; the Hurwitz test of a 2 x 2 matrix (trace $<0$, determinant $>0$); what an LQR gain and a Riccati equation are |
# | **Time** | about 75 minutes (45 reading and running, 30 for the five exercises, 9 points) |
#
# Each agent $\dot x_i = A x_i + B u_i$ (eq. (3)) applies the same gain $K$ to the delayed
# differences it receives. This lesson writes the protocol agent by agent, checks that the
# Kronecker form of the global dynamics (eq. (6)) is the same thing, and follows Lemma 1
# from agent states $x$ to relative states $z$ (eq. (7)). Without delay, $z$ splits into
# modes $A - \lambda_i BK$, one per nonzero Laplacian eigenvalue: the first computed test
# of whether consensus is possible at all.

# %%
# On Colab (or wherever lessonlib is missing), install it from the repository.
import importlib.util
import subprocess
import sys

if importlib.util.find_spec("lessonlib") is None:
    subprocess.run([sys.executable, "-m", "pip", "install", "-q",
                    "lessonlib @ git+https://github.com/OWNER/lessonlib"], check=True)

# %%
import numpy as np
import scipy.linalg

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
print("U =\n", U + 0.0, "\nW =\n", W + 0.0)  # + 0.0 prints -0 as 0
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
# stable iff $0 < \lambda < 1/2$**. The slow mode $\lambda_1 = (3 - \sqrt 5)/2$ is; the fast
# one $\lambda_2 = (3 + \sqrt 5)/2$ is not. And $A - BK$ itself ($\lambda = 1$, trace $1$) is
# not Hurwitz, although the paper says it is.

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
# lesson 05 takes the example apart.

# %%
report = ll.hypotheses.report(system)
assert not report["zero_delay_consensus"].holds
report

# %% [markdown]
# ## A gain that works for every mode: the consensus LQR gain
#
# One gain $K$ must make *every* mode $A - \lambda_i BK$ Hurwitz at once. A classical
# construction does it from the linear-quadratic regulator. Let $X = X^T > 0$ solve the
# Riccati equation
#
# $$A^T X + X A - X B B^T X + I = 0,$$
#
# so that $K_{\mathrm{lqr}} = B^T X$ is the LQR gain for the weights $Q = I$, $R = 1$, and
# take $K = c\,K_{\mathrm{lqr}}$. For a real eigenvalue $\lambda > 0$ the mode is
# $F_g = A - g\,B K_{\mathrm{lqr}}$ with $g = c\lambda$, and since $X B K_{\mathrm{lqr}} =
# X B B^T X$,
#
# $$F_g^T X + X F_g = A^T X + X A - 2g\, X B B^T X = -I - (2g - 1)\, X B B^T X .$$
#
# For $g \ge 1/2$ the right side is $\le -I < 0$: $w^T X w$ decreases along every such mode.
# This is LQR's **gain margin** $[1/2, \infty)$
# ([Safonov & Athans 1977](../docs/references.md#safonov-and-athans-1977)). With
# $c = 1/(2\lambda_{\min})$ every $g_i = \lambda_i/(2\lambda_{\min}) \ge 1/2$, so **every
# mode is Hurwitz, and one matrix $X$ is a Lyapunov matrix for all of them** (lesson 04 shows
# why Theorem 1's $I \otimes P$ needs exactly that). This is the "repaired gain" of these
# lessons, `ll.examples.repaired()`: the printed $A$, $B$, graph and $\mu$ with this $K$ (not
# the paper's). Computed:

# %%
X = scipy.linalg.solve_continuous_are(system.A, system.B, np.eye(2), np.eye(1))
K_lqr = system.B.T @ X
lam_min = lam[0]                                   # the smallest nonzero eigenvalue of L
assert np.allclose(ll.examples.repaired().system.K, K_lqr / (2 * lam_min))
for lam_i in lam:
    g = lam_i / (2 * lam_min)
    F = system.A - g * system.B @ K_lqr
    lyapunov = F.T @ X + X @ F
    assert np.allclose(lyapunov, -np.eye(2) - (2 * g - 1) * X @ system.B @ system.B.T @ X)
    print(f"lambda = {lam_i:.4f}: g = {g:.3f}, largest eigenvalue of F'X + XF = "
          f"{np.linalg.eigvalsh(lyapunov).max():.3f}, eig(F) = {np.round(np.linalg.eigvals(F), 3)}")

# %% [markdown]
# ## Move the gain
#
# Choose an example and a graph, and move the entries of $K$: the picture shows
# $\mathrm{eig}(A - \lambda_i BK)$ for each $\lambda_i$ (circles) and the eigenvalues of the
# whole $z$-system (crosses), which coincide. The report below follows. It opens on the
# printed example, whose fast mode is unstable.

# %%
demo = ll.teach.widgets.modes_demo()
demo

# %% [markdown]
# Driven from code (a second copy, so the demo above keeps showing the printed example):
# the printed gain fails; the repaired gain gives consensus without delay.

# %%
probe = ll.teach.widgets.modes_demo()
assert probe.verdict.holds is False
probe.set(example="repaired gain")
assert probe.verdict.holds
print(probe.status_text)

# %% [markdown]
# ## Exercises
#
# Replace each `None`, run the cell and the check below it.
#
# **Exercise 02.1** (2 points). Four agents in the plane are at the positions below (one
# row each). Compute the relative states $z_i = x_1 - x_{i+1}$ (a 3 x 2 array, one row per
# $z_i$). One point if only the sign is wrong.

# %%
positions = np.array([[1.0, 2.0], [0.5, -1.0], [3.0, 0.0], [-2.0, 4.0]])

# %% tags=["answer"]
my_z = None

# %% [markdown] tags=["solution"]
# *Solution.* Every $z_i$ is measured from agent 1: $z_1 = (1 - 0.5,\ 2 + 1) = (0.5, 3)$,
# $z_2 = (1 - 3,\ 2 - 0) = (-2, 2)$, $z_3 = (1 + 2,\ 2 - 4) = (3, -2)$.

# %% tags=["solution"]
my_z = positions[0] - positions[1:]

# %%
ll.teach.exercises.lesson02.check_relative_states(positions, my_z)

# %% [markdown]
# **Exercise 02.2** (2 points). For the graph of lesson 01's exercises (below), compute
# $\bar L_k = U L_k W$ for $k = 1, \dots, 5$ (an array of shape (5, 3, 3)), building $U$ and
# $W$ from their definitions in Lemma 1. One point if exactly one $\bar L_k$ is wrong.

# %%
graph = np.array([[0.0, 0.0, 1.0, 0.0],
                  [2.0, 0.0, 0.0, 1.0],
                  [0.0, 0.0, 0.0, 1.0],
                  [0.0, 0.0, 0.5, 0.0]])

# %% tags=["answer"]
my_Lbar = None

# %% [markdown] tags=["solution"]
# *Solution.* $U = [\mathbf 1_3, -I_3]$ and $W = [\mathbf 0^T; -I_3]$. For edge 1 $= (1, 3)$,
# $L_1$ has $+1$ at $(1, 1)$ and $-1$ at $(1, 3)$; $U L_1$ repeats row 1 of $L_1$ in every
# row, and $W$ drops the first column and flips the sign: every row of $\bar L_1$ is
# $(0, 1, 0)$.

# %% tags=["solution"]
U = np.hstack([np.ones((3, 1)), -np.eye(3)])
W = np.vstack([np.zeros((1, 3)), -np.eye(3)])
my_Lbar = np.array([U @ Lk @ W for Lk in ll.graphs.edge_laplacians(graph)])
assert np.allclose(my_Lbar[0], [[0, 1, 0]] * 3)

# %%
ll.teach.exercises.lesson02.check_reduced_laplacians(graph, my_Lbar)

# %% [markdown]
# **Exercise 02.3** (2 points, a derivation). For the printed $A$ and $B$ and any gain
# $K = [k_1, k_2]$, write the trace and the determinant of $A - \lambda BK$ as Python
# functions of $(\lambda, k_1, k_2)$. The check evaluates them at random points, so any
# equivalent form counts; one point each.

# %% tags=["answer"]
my_trace = None   # e.g. lambda lam, k1, k2: ...
my_det = None

# %% [markdown] tags=["solution"]
# *Solution.* $A - \lambda BK = \begin{bmatrix} -2 - \lambda k_1 & 2 - \lambda k_2 \\ -1 & 1
# \end{bmatrix}$: trace $-1 - \lambda k_1$, determinant $(-2 - \lambda k_1) + (2 - \lambda
# k_2) = -\lambda (k_1 + k_2)$.

# %% tags=["solution"]
def my_trace(lam, k1, k2):
    return -1 - lam * k1


def my_det(lam, k1, k2):
    return -lam * (k1 + k2)


# %%
ll.teach.exercises.lesson02.check_mode_trace_and_determinant(system.A, system.B, my_trace, my_det)

# %% [markdown]
# **Exercise 02.4** (2 points). Keep the printed $A$, $B$ and graph, and find a gain $K$
# (shape (1, 2)) with which the agents reach consensus without delay. The score counts the
# Hurwitz modes.

# %% tags=["answer"]
my_K = None

# %% [markdown] tags=["solution"]
# *Solution.* From exercise 02.3, for every $\lambda > 0$ the trace $-1 - \lambda k_1$ is
# negative and the determinant $-\lambda(k_1 + k_2)$ positive when $k_1 \ge 0$ and
# $k_1 + k_2 < 0$, e.g. $K = [1, -2]$: trace $-1 - \lambda$, determinant $\lambda$. This
# gain works on *every* graph with a spanning tree and real $\lambda_i$.

# %% tags=["solution"]
my_K = [[1.0, -2.0]]

# %%
ll.teach.exercises.lesson02.check_consensus_gain(system.A, system.B, system.adjacency, my_K)

# %% [markdown] tags=["solution"]
# The printed gain $K = [-2, -0.5]$ fails the trace condition for $\lambda > 1/2$: one of
# the two modes is Hurwitz, so it earns one point of two.

# %% tags=["solution", "slip"]
ll.teach.exercises.lesson02.check_consensus_gain(system.A, system.B, system.adjacency, system.K)

# %% [markdown]
# **Exercise 02.5** (1 point). In the graph below, agent 2 listens to agent 1 (weight 0.8),
# agent 3 to agents 1 and 2 (weights 0.5 and 0.7), agent 4 to agent 2 (weight 2.5). What is
# the smallest scale $c$ for which the gain-margin argument above guarantees that
# $K = c\,K_{\mathrm{lqr}}$ gives consensus without delay? (Hint: nobody listens "back",
# so what shape does $L$ have, and what are its eigenvalues?)

# %%
tree = ll.graphs.from_edges([(2, 1), (3, 1), (3, 2), (4, 2)], 4, weights=[0.8, 0.5, 0.7, 2.5],
                            one_based=True)

# %% tags=["answer"]
my_c = None

# %% [markdown] tags=["solution"]
# *Solution.* The graph has no cycle, so with the agents in this order $L$ is lower
# triangular and its eigenvalues are its diagonal, the weighted in-degrees $0$, $0.8$,
# $0.5 + 0.7 = 1.2$ and $2.5$. The argument needs $c\lambda_i \ge 1/2$ for every
# $\lambda_i$, i.e. $c \ge 1/(2\lambda_{\min}) = 1/1.6$.

# %% tags=["solution"]
my_c = 1 / (2 * 0.8)
assert np.allclose(np.sort(ll.graphs.laplacian_spectrum(tree).real), [0, 0.8, 1.2, 2.5])

# %%
ll.teach.exercises.lesson02.check_lqr_scale(tree, my_c)
