# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 01 · Graphs, Laplacians and Procedure 1
#
# | | |
# |---|---|
# | **You will** | read "who listens to whom" off a directed graph and its adjacency matrix; build the Laplacian $L = \mathcal D - \mathcal A$ and know why $0$ is always an eigenvalue; tell a directed spanning tree from strong connectivity; number the edges with Procedure 1 and build the per-edge Laplacians $L_k$ |
# | **You need** | lesson 00; eigenvalues of a small matrix by hand |
# | **Time** | about 60 minutes (35 reading and running, 25 for the four exercises, 7 points) |
#
# The agents talk over a **directed graph**. This lesson builds the objects the paper uses
# to describe it (Section II and the Appendix): the adjacency matrix $\mathcal A$, the
# in-degrees, the Laplacian $L = \mathcal D - \mathcal A$, directed spanning trees,
# Procedure 1 (the numbering $k$ of the edges) and the per-edge Laplacians $L_k$ with
# $\sum_k L_k = L$. Every claim is computed and checked by an `assert`.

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

import lessonlib as ll

# %% [markdown]
# ## Who listens to whom
#
# $a_{ij} > 0$ means that **agent $i$ receives the state of agent $j$** ("$i$ listens to $j$";
# $j$ is a neighbour of $i$, $j \in \mathcal N_i$). Information flows from $j$ to $i$. The
# graph of the paper's example has agent 2 listening to agents 1 and 3, and agent 3 listening
# to agent 2; nobody talks to agent 1.

# %%
adjacency = ll.graphs.paper_graph()
print(adjacency)

# %% [markdown]
# ## In-degree and Laplacian
#
# The in-degree of agent $i$ is $d_i = \sum_j a_{ij}$ (the sum of row $i$), $\mathcal D =
# \mathrm{diag}(d_i)$, and $L = \mathcal D - \mathcal A$. Every row of $L$ sums to zero,
# $L\,\mathbf 1_N = 0$, so $0$ is always an eigenvalue with eigenvector $\mathbf 1_N$: a
# consensus ($x_1 = \dots = x_N$) is invisible to $L$.
#
# The paper prints the Laplacian of its example as eq. (22). We type that printed matrix in
# (it is the paper's data, not a result) and check that the graph above has it.

# %%
L = ll.graphs.laplacian(adjacency)
D = np.diag(adjacency.sum(axis=1))
L_printed = np.array([[0, 0, 0], [-1, 2, -1], [0, -1, 1]])  # eq. (22), as printed
assert np.array_equal(L, D - adjacency)
assert np.array_equal(L, L_printed)
assert np.allclose(L @ np.ones(3), 0)
L

# %% [markdown]
# ## The spectrum of $L$
#
# For this $L$, expanding along the first row, $\det(sI - L) = s\,\big((s-2)(s-1) - 1\big)
# = s\,(s^2 - 3s + 1)$, so the eigenvalues are $0$ and $(3 \pm \sqrt 5)/2$. With a
# directed spanning tree, $0$ is a *simple* eigenvalue and the others have positive real
# part ([Ren & Beard 2005](../docs/references.md#ren-and-beard-2005); the paper's Remark II.2
# says "$\lambda_j > 0$", which is right only when the eigenvalues are real). These nonzero
# eigenvalues are the $\lambda_i$ that set the zero-delay modes $A - \lambda_i BK$ of
# lesson 02.

# %%
spectrum = ll.graphs.laplacian_spectrum(adjacency)
closed_form = np.array([0, (3 - np.sqrt(5)) / 2, (3 + np.sqrt(5)) / 2])
assert np.allclose(np.sort(spectrum.real), closed_form, atol=1e-12)
assert np.allclose(spectrum.imag, 0, atol=1e-12)

# %%
print("eig(L) =", np.round(np.sort(spectrum.real), 4))


# %% [markdown]
# ## Spanning trees versus strong connectivity
#
# A **root** is an agent whose state reaches every other agent along the arrows; the graph
# has a **directed spanning tree** when a root exists. The graph is **strongly connected**
# when every agent is a root.
#
# Assumption 1 of the paper asks for a strongly connected graph. **The paper's own example
# is not strongly connected**: agent 1 listens to nobody, so no information ever reaches
# it. It does have a spanning tree rooted at agent 1, and that is all Lemma 1 (lesson 02)
# needs.

# %%
roots = ll.graphs.roots(adjacency)
print("roots (1-based):", [r + 1 for r in roots])
assert roots == [0]
assert ll.graphs.has_spanning_tree(adjacency)
assert not ll.graphs.is_strongly_connected(adjacency)

# %% [markdown]
# Without a spanning tree, two groups of agents never hear from each other and the zero
# eigenvalue of $L$ is repeated: consensus is impossible whatever the gain. Here agents
# 1 and 2 both listen to nobody, and agent 3 listens to both: two leaders.

# %%
two_leaders = ll.graphs.from_edges([(3, 1), (3, 2)], 3, one_based=True)
zero_eigenvalues = np.sum(np.abs(ll.graphs.laplacian_spectrum(two_leaders)) < 1e-12)
assert ll.graphs.roots(two_leaders) == []
assert zero_eigenvalues == 2
ring = ll.graphs.directed_ring(4)
assert ll.graphs.is_strongly_connected(ring) and ll.graphs.roots(ring) == [0, 1, 2, 3]

# %% [markdown]
# ## Procedure 1: one index $k$ per edge
#
# Every edge carries its own delay $\tau_{ij}(t)$. The Appendix numbers the edges so that
# each delay gets one index:
#
# > $k = 0$; **for** $i = 1, \dots, N$: **for** $j \in \mathcal N_i$ (increasing):
# > $k \leftarrow k + 1$, $\tau_k = \tau_{ij}$.
#
# So edge $k = (i, j)$ has listener $i$ first, and the edges come row by row of
# $\mathcal A$. We write the procedure out literally and compare with `lessonlib`.

# %%
N = adjacency.shape[0]
by_hand = [(i, j) for i in range(N) for j in range(N) if adjacency[i, j] > 0]
edges = ll.graphs.procedure1_edges(adjacency)
assert edges == by_hand
print("k: (i, j), 1-based:", {k + 1: (i + 1, j + 1) for k, (i, j) in enumerate(edges)})

# %% [markdown]
# The drawing labels every arrow $j \to i$ with its $k$; roots are dark.

# %% tags=["figure"]
ll.teach.plotting.graph_figure(adjacency)

# %% [markdown]
# ## Per-edge Laplacians $L_k$
#
# $L_k$ is the Laplacian of the graph made of edge $k = (i, j)$ alone: $+a_{ij}$ at
# $(i, i)$, $-a_{ij}$ at $(i, j)$, zero elsewhere. The delayed term of eq. (6) is
# $\sum_k (L_k \otimes BK)\,x(t - \tau_k)$, and $\sum_k L_k = L$.

# %%
Lk = ll.graphs.edge_laplacians(adjacency)
for k, (i, j) in enumerate(edges):
    expected = np.zeros((N, N))
    expected[i, i], expected[i, j] = adjacency[i, j], -adjacency[i, j]
    assert np.array_equal(Lk[k], expected)
assert np.array_equal(Lk.sum(axis=0), L)
Lk

# %% [markdown]
# ## Build your own graph
#
# Choose a family and $N$, then pick two agents and tick or untick the edge box to add or
# remove "$i$ listens to $j$". The drawing (with Procedure 1's $k$), $L$, the $L_k$, the
# spectrum and the connectivity verdict follow.

# %%
demo = ll.teach.widgets.graph_demo()
demo

# %% [markdown]
# The same demo can be driven from code (here a second copy, so that the one above keeps
# showing the paper's graph). Cutting the ring $1 \to 2 \to 3 \to 4 \to 1$ at the arrow
# $4 \to 1$ leaves the path $1 \to 2 \to 3 \to 4$: still a spanning tree (root 1), no
# longer strongly connected.

# %%
probe = ll.teach.widgets.graph_demo(family="directed ring", N=4)
assert probe.verdict.holds and "strongly connected" in probe.status_text
probe.set(listener=0, source=3)  # agent 1 listens to agent 4
probe.controls["edge"].value = False
assert not ll.graphs.is_strongly_connected(probe.adjacency)
assert ll.graphs.roots(probe.adjacency) == [0]
print(probe.status_text)

# %% [markdown]
# ## Exercises
#
# All four use the weighted graph below, given (as in the paper) by its adjacency matrix:
# row $i$ holds the weights $a_{ij}$ of the agents that agent $i$ listens to. Replace each
# `None`, run the cell and the check below it.

# %%
exercise_graph = np.array([[0.0, 0.0, 1.0, 0.0],
                           [2.0, 0.0, 0.0, 1.0],
                           [0.0, 0.0, 0.0, 1.0],
                           [0.0, 0.0, 0.5, 0.0]])

# %% [markdown]
# **Exercise 01.1** (2 points). Write down its Laplacian $L = \mathcal D - \mathcal A$ (a
# 4 x 4 list of lists or array). One point if a single row is wrong.

# %% tags=["answer"]
my_L = None

# %% [markdown] tags=["solution"]
# *Solution.* Row $i$ of $L$ has the weighted in-degree $d_i = \sum_j a_{ij}$ on the diagonal
# and $-a_{ij}$ at column $j$: $d_1 = 1$, $d_2 = 2 + 1 = 3$, $d_3 = 1$, $d_4 = 0.5$.

# %% tags=["solution"]
my_L = [[1, 0, -1, 0],
        [-2, 3, 0, -1],
        [0, 0, 1, -1],
        [0, 0, -0.5, 0.5]]

# %%
ll.teach.exercises.lesson01.check_laplacian(exercise_graph, my_L)

# %% [markdown]
# **Exercise 01.2** (2 points). List its edges $(i, j)$, 1-based, in the order of
# Procedure 1. One point for the right edges in another order.

# %% tags=["answer"]
my_edges = None

# %% [markdown] tags=["solution"]
# *Solution.* Procedure 1 runs over the listeners $i = 1, \dots, 4$ and, for each, over its
# neighbours $j$ in increasing order: agent 1 listens to 3; agent 2 to 1 and 4; agent 3 to
# 4; agent 4 to 3. So $r = 5$ and, e.g., $\tau_3 = \tau_{24}$.

# %% tags=["solution"]
my_edges = [(1, 3), (2, 1), (2, 4), (3, 4), (4, 3)]

# %%
ll.teach.exercises.lesson01.check_procedure1_edges(exercise_graph, my_edges)

# %% [markdown]
# A common slip is to write the edges as arrows $j \to i$ instead of pairs (listener,
# neighbour): the check recognises it.

# %% tags=["solution", "slip"]
ll.teach.exercises.lesson01.check_procedure1_edges(exercise_graph, [(j, i) for i, j in my_edges])

# %% [markdown]
# **Exercise 01.3** (1 point). Write down $L_3$, the per-edge Laplacian of edge $k = 3$ of
# Procedure 1 (a 4 x 4 array).

# %% tags=["answer"]
my_L3 = None

# %% [markdown] tags=["solution"]
# *Solution.* Edge 3 is $(2, 4)$, "agent 2 listens to agent 4" with $a_{24} = 1$: $L_3$ is the
# Laplacian of the graph with that edge alone, $+1$ at $(2, 2)$ and $-1$ at $(2, 4)$.

# %% tags=["solution"]
my_L3 = np.zeros((4, 4))
my_L3[1, 1], my_L3[1, 3] = 1.0, -1.0

# %%
ll.teach.exercises.lesson01.check_edge_laplacian(exercise_graph, 3, my_L3)

# %% [markdown]
# **Exercise 01.4** (2 points). Which agents are roots? (A list of 1-based agent numbers;
# it may be empty. One point off for each agent too many or missing.)

# %% tags=["answer"]
my_roots = None

# %% [markdown] tags=["solution"]
# *Solution.* Follow the arrows $j \to i$ (from the agent heard to the listener). From
# agent 3: $3 \to 1 \to 2$ and $3 \to 4$; from agent 4: $4 \to 3 \to 1$ and $4 \to 2$.
# So agents 3 and 4 reach everybody. Nobody listens to agent 2, so it reaches nobody, and
# agent 1 reaches only agent 2. The roots are 3 and 4: a spanning tree, not strongly
# connected.

# %% tags=["solution"]
my_roots = [3, 4]
assert ll.graphs.has_spanning_tree(exercise_graph)
assert not ll.graphs.is_strongly_connected(exercise_graph)

# %%
ll.teach.exercises.lesson01.check_roots(exercise_graph, my_roots)
