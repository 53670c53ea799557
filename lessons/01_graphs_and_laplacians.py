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
# The agents talk over a **directed graph**. This lesson builds the objects the paper uses
# to describe it (Section 2.2 and the Appendix): the adjacency matrix $\mathcal A$, the
# in-degrees, the Laplacian $L = \mathcal D - \mathcal A$, directed spanning trees,
# Procedure 1 (the numbering $k$ of the edges) and the per-edge Laplacians $L_k$ with
# $\sum_k L_k = L$. Every claim is computed and checked by an `assert`.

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
# = s\,(s^2 - 3s + 1)$, so the eigenvalues are $0$ and $(3 \pm \sqrt 5)/2$. The paper's
# Remark: with a spanning tree, $0$ is a *simple* eigenvalue and the others have positive
# real part. These nonzero eigenvalues are the $\lambda_i$ that set the zero-delay modes
# $A - \lambda_i BK$ of lesson 02.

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
# The demo can also be driven from code. Cutting the ring $1 \to 2 \to 3 \to 4 \to 1$ at
# the arrow $4 \to 1$ leaves the path $1 \to 2 \to 3 \to 4$: still a spanning tree (root 1),
# no longer strongly connected.

# %%
demo.set(family="directed ring", N=4)
assert demo.verdict and "strongly connected" in demo.status_text
demo.set(listener=0, source=3)  # agent 1 listens to agent 4
demo.controls["edge"].value = False
assert not ll.graphs.is_strongly_connected(demo.adjacency)
assert ll.graphs.roots(demo.adjacency) == [0]
print(demo.status_text)

# %% [markdown]
# ## Exercises
#
# Each check says whether your answer is right and, if not, what kind of mistake it is.
# Replace each `None` and run the cell. Worked solutions are in `solutions/`.
#
# In all three, the graph has four agents: agent 2 listens to 1, agent 3 listens to 2 and
# to 4, agent 4 listens to 1 and to 3.

# %%
exercise_graph = ll.graphs.from_edges([(2, 1), (3, 2), (3, 4), (4, 1), (4, 3)], 4,
                                      one_based=True)

# %% [markdown]
# **Exercise 1.** Write down its Laplacian $L = \mathcal D - \mathcal A$ (a 4 x 4 list of
# lists or array).

# %%
my_L = None
ll.teach.exercises.check_laplacian(exercise_graph, my_L)

# %% [markdown]
# **Exercise 2.** List its edges $(i, j)$, 1-based, in the order of Procedure 1.

# %%
my_edges = None
ll.teach.exercises.check_procedure1_edges(exercise_graph, my_edges)

# %% [markdown]
# **Exercise 3.** Which agents are roots? (A list of 1-based agent numbers; it may be empty.)

# %%
my_roots = None
ll.teach.exercises.check_roots(exercise_graph, my_roots)
