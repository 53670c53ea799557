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
# | **You will** | compute the protocol agent by agent and in Kronecker form, eq. (6), with the course's sign, and see they agree; build Lemma 1's $U$, $W$ and $\bar L_k = U L_k W$ in numpy and follow the reduction to eq. (7), including the step of its proof that needs repair; split the delay-free $z$-system into modes $A - \lambda_i BK$; derive why the LQR gain scaled by $1/(2\lambda_{\min})$ works for every mode |
# | **You need** | lessons 00–01; the Kronecker product and its rule $(A\otimes B)(C\otimes D) = AC\otimes BD$; the Hurwitz test of a 2 x 2 matrix (trace $<0$, determinant $>0$); what an LQR gain and a Riccati equation are |
# | **Time** | about 75 minutes (45 reading and running, 30 for the five exercises, 10 points) |
#
# Each agent $\dot x_i = A x_i + B u_i$ (eq. (3)) applies one gain $K$ to the delayed
# differences it receives. We write the protocol agent by agent, build the Kronecker form of
# the global dynamics (eq. (6)) and check that both are the same thing, then follow Lemma 1
# from agent states $x$ to relative states $z$ (eq. (7)). Without delay, $z$ splits into modes
# $A - \lambda_i BK$, one per nonzero Laplacian eigenvalue: the first test of whether
# consensus is possible at all.

# %% tags=["setup"]
# On Colab (or wherever lessonlib is missing), install it from the repository.
import importlib.util
import subprocess
import sys

if importlib.util.find_spec("lessonlib") is None:
    subprocess.run([sys.executable, "-m", "pip", "install", "-q",
                    "lessonlib @ git+https://github.com/OWNER/lessonlib@v0.2.0"], check=True)

# %%
import numpy as np
import scipy.linalg

import lessonlib as ll

system = ll.examples.paper().system     # A, B, K and the graph exactly as printed
A, B, K, adjacency = system.A, system.B, system.K, system.adjacency
N, n, r = system.N, system.n, system.r
edges, Lk = system.edges, system.edge_laplacians          # lesson 01
rng = np.random.default_rng(0)

# %% [markdown]
# ## The protocol, and its sign
#
# `lessonlib` and Theorem 1 use
#
# $$u_i(t) = K \sum_{j \in \mathcal N_i} a_{ij}\,\big(x_j(t-\tau_{ij}(t)) - x_i(t-\tau_{ij}(t))\big).$$
#
# **The paper's eq. (4) prints $(x_i - x_j)$: it is this protocol with $K$ replaced by $-K$.**
# Theorem 1, the proof of Lemma 1 and "$A - BK$ Hurwitz" are written in the form above, so it
# is the one used everywhere here.
#
# Edge $k = (i, j)$ carries the delay $\tau_k(t) = \tau_{ij}(t)$, so agent $i$ reads both
# $x_i$ and $x_j$ at $t - \tau_k(t)$. Give every edge its own delayed states and compute the
# inputs agent by agent:

# %%
x = rng.standard_normal((N, n))                 # x_i(t), one row per agent
x_delayed = rng.standard_normal((r, N, n))      # every agent's state at t - tau_k, per edge k
u = np.zeros((N, system.m))
for k, (i, j) in enumerate(edges):
    u[i] += adjacency[i, j] * K @ (x_delayed[k, j] - x_delayed[k, i])
x_dot = x @ A.T + u @ B.T                       # eq. (5): x_i' = A x_i + B u_i, every agent
assert np.allclose(u, ll.protocol.control_inputs(system, x_delayed))
assert np.allclose(u[0], 0)                      # agent 1 listens to nobody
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
# Built with `np.kron`, it gives the same right-hand side as the agent-by-agent loop:

# %%
BK = B @ K
A0 = np.kron(np.eye(N), A)
A_k = [-np.kron(Lk[k], BK) for k in range(r)]
kron_rhs = A0 @ x.ravel() + sum(A_k[k] @ x_delayed[k].ravel() for k in range(r))
assert np.allclose(kron_rhs, x_dot.ravel(), atol=1e-12)
assert np.allclose(A0, system.global_system.A0) and np.allclose(A_k, system.global_system.Ak)

# %% [markdown]
# ## Lemma 1: relative states
#
# Measure every agent from agent 1: $z_i = x_1 - x_{i+1}$, $i = 1, \dots, N-1$, i.e.
# $z = (U \otimes I_n)\,x$ with $U = [\mathbf 1_{N-1}, -I_{N-1}]$ (eq. (23)). With
# $W = [\mathbf 0^T; -I_{N-1}]$, $UW = I_{N-1}$ and $\bar L_k = U L_k W$, Lemma 1 says
#
# $$\dot z(t) = (I_{N-1} \otimes A)\,z(t) - \sum_{k=1}^r (\bar L_k \otimes BK)\,z(t - \tau_k(t))
# \qquad \text{(eq. (7))},$$
#
# and that consensus follows when this system is asymptotically stable. In numpy:

# %%
U = np.hstack([np.ones((N - 1, 1)), -np.eye(N - 1)])
W = np.vstack([np.zeros((1, N - 1)), -np.eye(N - 1)])
Lbar = np.array([U @ Lk[k] @ W for k in range(r)])
assert np.array_equal(U @ W, np.eye(N - 1))
assert np.allclose(Lbar, system.reduced_laplacians)
print("U =\n", U + 0.0, "\nW =\n", W + 0.0)             # + 0.0 prints -0 as 0
Lbar

# %% [markdown]
# Check eq. (7) on the random states: $(U \otimes I)$ applied to eq. (6) equals eq. (7)
# evaluated at $z = (U \otimes I)x$ and $z(t - \tau_k) = (U \otimes I)x(t - \tau_k)$.

# %%
Ukron = np.kron(U, np.eye(n))
z, z_delayed = Ukron @ x.ravel(), x_delayed.reshape(r, -1) @ Ukron.T
z_rhs = np.kron(np.eye(N - 1), A) @ z - sum(np.kron(Lbar[k], BK) @ z_delayed[k] for k in range(r))
assert np.allclose(Ukron @ kron_rhs, z_rhs, atol=1e-12)

# %% [markdown]
# **A step of the proof that needs a second look.** The Appendix writes $x = (W \otimes I_n)
# z$. That holds only when $x_1 = 0$: in general $W U x = x - \mathbf 1_N \otimes x_1$. The
# lemma survives because every $L_k$ has zero row sums, $L_k \mathbf 1 = 0$, so the missing
# $\mathbf 1 \otimes x_1$ never reaches the delayed terms, and $U$ removes it from
# $(I_N \otimes A)\,x$ too ([errata E4](../docs/errata.md)).

# %%
WUx = (np.kron(W @ U, np.eye(n)) @ x.ravel()).reshape(N, n)
assert not np.allclose(WUx, x)                    # x = (W kron I) z is false here ...
assert np.allclose(WUx, x - x[0])                 # ... it drops 1 kron x_1
assert np.allclose(Lk @ np.ones(N), 0)            # L_k 1 = 0 for every k

# %% [markdown]
# ## The eigenvalues of $\bar L = \sum_k \bar L_k$
#
# With $V = [\mathbf 1_N, W]$ (whose inverse has rows $e_1^T$ and $U$), $V^{-1} L V$ is block
# triangular with blocks $0$ and $\bar L$, so the eigenvalues of $\bar L$ are those of $L$
# with one zero removed, for every Laplacian: here $(3 \pm \sqrt 5)/2$ (lesson 01).

# %%
V = np.hstack([np.ones((N, 1)), W])
block = np.linalg.inv(V) @ system.laplacian @ V
assert np.allclose(block[1:, 0], 0) and np.allclose(block[1:, 1:], Lbar.sum(axis=0))
lam = np.sort(np.linalg.eigvals(Lbar.sum(axis=0)).real)
assert np.allclose(lam, [(3 - np.sqrt(5)) / 2, (3 + np.sqrt(5)) / 2])

# %% [markdown]
# ## Without delay: one mode per eigenvalue
#
# With every $\tau_k = 0$, eq. (7) is $\dot z = (I \otimes A - \bar L \otimes BK)\,z$. With
# $\bar L = T\,\mathrm{diag}(\lambda_i)\,T^{-1}$, the change of variables $z = (T \otimes I)w$
# splits it into $N - 1$ modes $\dot w_i = (A - \lambda_i BK)\,w_i$. **Consensus without delay
# holds exactly when every $A - \lambda_i BK$ is Hurwitz** (and the graph has a spanning tree).
#
# For the printed data, $A - \lambda BK = \begin{bmatrix} -2 + 2\lambda & 2 + \lambda/2 \\ -1
# & 1\end{bmatrix}$, with trace $2\lambda - 1$ and determinant $5\lambda/2$: **the mode
# $\lambda$ is stable iff $0 < \lambda < 1/2$**. The slow mode $\lambda_1 = (3 - \sqrt 5)/2$
# is; the fast one $\lambda_2 = (3 + \sqrt 5)/2$ is not. And $A - BK$ itself ($\lambda = 1$,
# trace $1$) is not Hurwitz, although the paper says it is.

# %%
T_eig, T = np.linalg.eig(Lbar.sum(axis=0))
F = np.kron(np.eye(N - 1), A) - np.kron(Lbar.sum(axis=0), BK)
blocks = np.kron(np.linalg.inv(T), np.eye(n)) @ F @ np.kron(T, np.eye(n))
for i, lam_i in enumerate(T_eig.real):
    mode = A - lam_i * BK
    assert np.allclose(blocks[i * n:(i + 1) * n, i * n:(i + 1) * n], mode)
    assert np.isclose(np.trace(mode), 2 * lam_i - 1) and np.isclose(np.linalg.det(mode), 2.5 * lam_i)
    print(f"lambda = {lam_i:.4f}: eig(A - lambda BK) = {np.round(np.linalg.eigvals(mode), 4)}")
assert not ll.lemma1.modes(system).hurwitz

# %% [markdown]
# So **the printed example does not reach consensus even without delay**, and no delay bound
# can be certified for it. The hypothesis report collects this and the other checks:

# %%
report = ll.hypotheses.report(system)
assert not report["zero_delay_consensus"].holds
report

# %% [markdown]
# ## A gain that works for every mode: the consensus LQR gain
#
# One gain must make *every* mode $A - \lambda_i BK$ Hurwitz at once. Let $X = X^T > 0$ solve
# the Riccati equation $A^T X + X A - X B B^T X + I = 0$, so that $K_{\mathrm{lqr}} = B^T X$ is
# the LQR gain for the weights $Q = I$, $R = 1$, and take $K = c\,K_{\mathrm{lqr}}$. For a real
# $\lambda > 0$ the mode is $F_g = A - g\,B K_{\mathrm{lqr}}$ with $g = c\lambda$, and since
# $X B K_{\mathrm{lqr}} = X B B^T X$,
#
# $$F_g^T X + X F_g = A^T X + X A - 2g\, X B B^T X = -I - (2g - 1)\, X B B^T X .$$
#
# For $g \ge 1/2$ the right side is $\le -I$: $w^T X w$ decreases along every such mode. This is
# LQR's **gain margin** $[1/2, \infty)$ ([Safonov & Athans 1977](../docs/references.md#safonov-and-athans-1977)).
# With $c = 1/(2\lambda_{\min})$ every $g_i = \lambda_i/(2\lambda_{\min}) \ge 1/2$: **every mode
# is Hurwitz, with one matrix $X$ a Lyapunov matrix for all of them** (lesson 04 shows why
# Theorem 1's $I \otimes P$ needs exactly that). This is the "repaired gain" of these lessons,
# `ll.examples.repaired()`: the printed $A$, $B$, graph and $\mu$ with this $K$, not the paper's.

# %%
X = scipy.linalg.solve_continuous_are(A, B, np.eye(2), np.eye(1))
K_lqr = B.T @ X
assert np.allclose(ll.examples.repaired().system.K, K_lqr / (2 * lam[0]))
for lam_i in lam:
    g = lam_i / (2 * lam[0])
    F_g = A - g * B @ K_lqr
    lyapunov = F_g.T @ X + X @ F_g
    assert np.allclose(lyapunov, -np.eye(2) - (2 * g - 1) * X @ B @ B.T @ X)
    print(f"lambda = {lam_i:.4f}: g = {g:.3f}, largest eigenvalue of F'X + XF = "
          f"{np.linalg.eigvalsh(lyapunov).max():.3f}, eig(F) = {np.round(np.linalg.eigvals(F_g), 3)}")

# %% [markdown]
# ## Move the gain
#
# Choose an example and a graph and move the entries of $K$: the picture shows
# $\mathrm{eig}(A - \lambda_i BK)$ for each $\lambda_i$ (circles) and the eigenvalues of the
# whole $z$-system (crosses), which coincide. It opens on the printed example, whose fast mode
# is unstable.

# %%
demo = ll.teach.demos.modes_demo()
demo

# %% [markdown]
# Driven from code (a second copy): the printed gain fails, the repaired gain gives consensus
# without delay.

# %%
probe = ll.teach.demos.modes_demo()
assert probe.verdict.holds is False
probe.set(example="repaired gain")
assert probe.verdict.holds
print(probe.status_text)

# %% [markdown]
# ## Exercises
#
# Exercises 02.1 and 02.2 ask for **functions**, run on random states and digraphs this page
# does not show; calling the `lessonlib` function you are asked to write scores 0. Full points
# when every case is right, half when at least half are.
#
# **Exercise 02.1** (2 points). `relative_states(x)` returns $z$ (shape $(N-1, n)$, row $i$
# holding $z_i = x_1 - x_{i+1}$) from the agents' states $x$ (shape $(N, n)$).

# %% tags=["answer"]
my_relative_states = None

# %% tags=["solution"]
def my_relative_states(x):
    return x[0] - x[1:]


# %%
ll.teach.exercises.lesson02.check_relative_states(my_relative_states)

# %% [markdown]
# **Exercise 02.2** (2 points). `reduced_laplacians(Lk)` returns $\bar L_k = U L_k W$ for a
# stack of $L_k$ (shape $(r, N, N)$), building $U$ and $W$ from their definitions.

# %% tags=["answer"]
my_reduced_laplacians = None

# %% tags=["solution"]
def my_reduced_laplacians(Lk):
    N = Lk.shape[-1]
    U = np.hstack([np.ones((N - 1, 1)), -np.eye(N - 1)])
    W = np.vstack([np.zeros((1, N - 1)), -np.eye(N - 1)])
    return np.array([U @ L @ W for L in Lk]).reshape(len(Lk), N - 1, N - 1)


# %%
ll.teach.exercises.lesson02.check_reduced_laplacians(my_reduced_laplacians)

# %% [markdown]
# **Exercise 02.3** (2 points, a derivation). For the printed $A$ and $B$ and any gain
# $K = [k_1, k_2]$, write the trace and the determinant of $A - \lambda BK$ as Python functions
# of $(\lambda, k_1, k_2)$. The check evaluates them at random points, so any equivalent form
# counts; one point each.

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
ll.teach.exercises.lesson02.check_mode_trace_and_determinant(my_trace, my_det)

# %% [markdown]
# **Exercise 02.4** (2 points). Keep the printed $A$, $B$ and graph, and find a gain $K$
# (shape (1, 2)) with which the agents reach consensus without delay. Points in proportion to
# the Hurwitz modes.

# %% tags=["answer"]
my_K = None

# %% [markdown] tags=["solution"]
# *Solution.* From exercise 02.3, for every $\lambda > 0$ the trace $-1 - \lambda k_1$ is
# negative and the determinant $-\lambda(k_1 + k_2)$ positive when $k_1 \ge 0$ and
# $k_1 + k_2 < 0$, e.g. $K = [1, -2]$. This gain works on *every* graph with a spanning tree
# and real $\lambda_i$.

# %% tags=["solution"]
my_K = [[1.0, -2.0]]

# %%
ll.teach.exercises.lesson02.check_consensus_gain(my_K)

# %% [markdown]
# **Exercise 02.5** (1 point). In the graph below, agent 2 listens to agent 1 (weight 0.8),
# agent 3 to agents 1 and 2 (weights 0.5 and 0.7), agent 4 to agent 2 (weight 2.5). What is the
# smallest scale $c$ for which the gain-margin argument above guarantees that
# $K = c\,K_{\mathrm{lqr}}$ gives consensus without delay? (Hint: nobody listens "back", so
# what shape does $L$ have, and what are its eigenvalues?)

# %%
tree = ll.teach.exercises.lesson02.TREE
tree

# %% tags=["answer"]
my_c = None

# %% [markdown] tags=["solution"]
# *Solution.* The graph has no cycle, so with the agents in this order $L$ is lower triangular
# and its eigenvalues are its diagonal, the weighted in-degrees; the argument needs
# $c\lambda_i \ge 1/2$ for every nonzero $\lambda_i$, i.e. $c \ge 1/(2\lambda_{\min})$.

# %% tags=["solution"]
in_degrees = tree.sum(axis=1)
my_c = 1 / (2 * in_degrees[in_degrees > 0].min())

# %%
ll.teach.exercises.lesson02.check_lqr_scale(my_c)
