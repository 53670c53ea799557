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
# | **You will** | read "who listens to whom" off a directed graph and its adjacency matrix; build the Laplacian $L = \mathcal D - \mathcal A$ in numpy and see why $0$ is always an eigenvalue; tell a directed spanning tree from strong connectivity; number the edges with Procedure 1 and build the per-edge Laplacians $L_k$; then write each of these as a function that works on any weighted digraph |
# | **You need** | lesson 00; eigenvalues of a small matrix by hand; numpy arrays and loops |
# | **Time** | about 60 minutes (30 reading and running, 30 for the four exercises, 8 points) |
#
# The agents talk over a **directed graph**. This lesson builds, in a few lines of numpy each,
# the objects the paper uses to describe it (Section II and the Appendix): the adjacency
# matrix $\mathcal A$, the in-degrees, the Laplacian $L = \mathcal D - \mathcal A$, directed
# spanning trees, Procedure 1 (the numbering $k$ of the edges) and the per-edge Laplacians
# $L_k$ with $\sum_k L_k = L$. `lessonlib` holds the same constructions, tested; each cell
# compares what it built with it. In the exercises you write them yourself, for any weighted
# digraph: the checks run your functions on random graphs this page does not show.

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

import lessonlib as ll

# %% [markdown]
# ## Who listens to whom
#
# $a_{ij} > 0$ means that **agent $i$ receives the state of agent $j$** ("$i$ listens to $j$";
# $j$ is a neighbour of $i$, $j \in \mathcal N_i$). Information flows from $j$ to $i$. In the
# paper's example agent 2 listens to agents 1 and 3, agent 3 listens to agent 2, and nobody
# talks to agent 1. Row $i$ of $\mathcal A$ lists whom agent $i$ listens to:

# %%
adjacency = np.array([[0.0, 0.0, 0.0],     # agent 1 listens to nobody
                      [1.0, 0.0, 1.0],     # agent 2 listens to agents 1 and 3
                      [0.0, 1.0, 0.0]])    # agent 3 listens to agent 2
assert np.array_equal(adjacency, ll.graphs.paper_graph())

# %% [markdown]
# ## In-degree and Laplacian
#
# The in-degree of agent $i$ is $d_i = \sum_j a_{ij}$, the sum of row $i$; $\mathcal D =
# \mathrm{diag}(d_i)$ and $L = \mathcal D - \mathcal A$. Every row of $L$ sums to zero,
# $L\mathbf 1_N = 0$: $0$ is always an eigenvalue, with eigenvector $\mathbf 1_N$, so a
# consensus $x_1 = \dots = x_N$ is invisible to $L$. The paper prints this Laplacian as
# eq. (22); we type that printed matrix in (it is the paper's data) and compare.

# %%
in_degrees = adjacency.sum(axis=1)
L = np.diag(in_degrees) - adjacency
L_printed = np.array([[0, 0, 0], [-1, 2, -1], [0, -1, 1]])      # eq. (22), as printed
assert np.array_equal(L, L_printed)
assert np.allclose(L @ np.ones(3), 0)
assert np.array_equal(L, ll.graphs.laplacian(adjacency))
L

# %% [markdown]
# ## The spectrum of $L$
#
# Expanding along the first row, $\det(sI - L) = s\,\big((s-2)(s-1) - 1\big) = s\,(s^2 - 3s +
# 1)$: the eigenvalues are $0$ and $(3 \pm \sqrt 5)/2$. With a directed spanning tree, $0$ is a
# *simple* eigenvalue and the others have positive real part
# ([Ren & Beard 2005](../docs/references.md#ren-and-beard-2005); the paper's Remark II.2 says
# "$\lambda_j > 0$", which is right only when they are real). These nonzero eigenvalues are the
# $\lambda_i$ of the modes $A - \lambda_i BK$ of lesson 02.

# %%
eigenvalues = np.sort(np.linalg.eigvals(L).real)
assert np.allclose(eigenvalues, [0, (3 - np.sqrt(5)) / 2, (3 + np.sqrt(5)) / 2], atol=1e-12)
print("eig(L) =", np.round(eigenvalues, 4))

# %% [markdown]
# ## Spanning trees versus strong connectivity
#
# A **root** is an agent whose state reaches every other agent along the arrows $j \to i$;
# the graph has a **directed spanning tree** when a root exists, and is **strongly connected**
# when every agent is a root. Here agent 1's state reaches agent 2 (who listens to it) and,
# through agent 2, agent 3; agent 2's state never reaches agent 1, who listens to nobody.
#
# Assumption 1 of the paper asks for a strongly connected graph. **The paper's own example is
# not strongly connected.** It has a spanning tree rooted at agent 1, and that is all Lemma 1
# (lesson 02) needs. (Exercise 01.4 asks you to write the search for roots.)

# %%
roots = ll.graphs.roots(adjacency)
print("roots (1-based):", [r + 1 for r in roots])
assert roots == [0] and not ll.graphs.is_strongly_connected(adjacency)

# %% [markdown]
# Without a spanning tree two groups of agents never hear from each other, and the zero
# eigenvalue of $L$ is repeated: consensus is impossible whatever the gain. Here agents 1 and 2
# both listen to nobody, and agent 3 listens to both:

# %%
two_leaders = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
zeros = np.sum(np.abs(np.linalg.eigvals(np.diag(two_leaders.sum(axis=1)) - two_leaders)) < 1e-12)
assert ll.graphs.roots(two_leaders) == [] and zeros == 2
print("eigenvalue 0 of L repeated", zeros, "times: no spanning tree")

# %% [markdown]
# ## Procedure 1: one index $k$ per edge
#
# Every edge carries its own delay $\tau_{ij}(t)$. The Appendix numbers the edges so that each
# delay gets one index:
#
# > $k = 0$; **for** $i = 1, \dots, N$: **for** $j \in \mathcal N_i$ (increasing):
# > $k \leftarrow k + 1$, $\tau_k = \tau_{ij}$.
#
# Written literally (0-based in Python, printed 1-based as in the paper):

# %%
N = len(adjacency)
edges = []
for i in range(N):                      # the listeners, in order
    for j in range(N):                  # its neighbours, in increasing order
        if adjacency[i, j] > 0:
            edges.append((i, j))        # edge k = len(edges): tau_k = tau_ij
print({k + 1: (i + 1, j + 1) for k, (i, j) in enumerate(edges)})
assert edges == ll.graphs.procedure1_edges(adjacency)

# %% [markdown]
# So $\tau_1 = \tau_{21}$, $\tau_2 = \tau_{23}$, $\tau_3 = \tau_{32}$: listener first, row by
# row of $\mathcal A$. The drawing labels every arrow $j \to i$ with its $k$; roots are dark.

# %% tags=["figure"]
ll.teach.plotting.graph_figure(adjacency)

# %% [markdown]
# ## Per-edge Laplacians $L_k$
#
# $L_k$ is the Laplacian of the graph made of edge $k = (i, j)$ alone: $+a_{ij}$ at $(i, i)$,
# $-a_{ij}$ at $(i, j)$, zero elsewhere. The delayed term of eq. (6) is
# $\sum_k (L_k \otimes BK)\,x(t - \tau_k)$: edge $k$ acts with its own delay. Built from the
# edges above, they add up to $L$:

# %%
Lk = np.zeros((len(edges), N, N))
for k, (i, j) in enumerate(edges):
    Lk[k, i, i] = adjacency[i, j]
    Lk[k, i, j] = -adjacency[i, j]
assert np.array_equal(Lk.sum(axis=0), L)
assert np.array_equal(Lk, ll.graphs.edge_laplacians(adjacency))
Lk

# %% [markdown]
# ## Build your own graph
#
# Choose a family and $N$, then pick two agents and tick or untick the edge box to add or
# remove "$i$ listens to $j$". The drawing (with Procedure 1's $k$), $L$, the $L_k$, the
# spectrum and the connectivity verdict follow.

# %%
demo = ll.teach.demos.graph_demo()
demo

# %% [markdown]
# The same demo driven from code (a second copy, so that the one above keeps the paper's
# graph): cutting the ring $1 \to 2 \to 3 \to 4 \to 1$ at the arrow $4 \to 1$ leaves the path
# $1 \to 2 \to 3 \to 4$, still a spanning tree (root 1), no longer strongly connected.

# %%
probe = ll.teach.demos.graph_demo(family="directed ring", N=4)
assert probe.verdict.holds and ll.graphs.is_strongly_connected(probe.adjacency)
probe.set(listener=1, source=4, edge=False)     # agent 1 stops listening to agent 4
assert ll.graphs.roots(probe.adjacency) == [0]
print(probe.status_text)

# %% [markdown]
# ## Exercises: write them yourself
#
# Each exercise asks for a **function** of a weighted adjacency matrix (a numpy array, row
# $i$ holding the weights $a_{ij}$ of the agents that agent $i$ listens to). Replace `None` by
# your function and run the check below it: it calls your function on random weighted digraphs
# of 2 to 6 agents that this page does not show and compares with `lessonlib`. Calling the
# `lessonlib` function you are asked to write scores 0. Full points when every graph is right,
# half when at least half are.
#
# **Exercise 01.1** (2 points). `laplacian(adjacency)` returns $L = \mathcal D - \mathcal A$.

# %% tags=["answer"]
my_laplacian = None

# %% tags=["solution"]
def my_laplacian(adjacency):
    return np.diag(adjacency.sum(axis=1)) - adjacency


# %%
ll.teach.exercises.lesson01.check_laplacian(my_laplacian)

# %% [markdown]
# **Exercise 01.2** (2 points). `procedure1(adjacency)` returns the list of edges $(i, j)$,
# **1-based** as in the paper, in the order of Procedure 1.

# %% tags=["answer"]
my_procedure1 = None

# %% tags=["solution"]
def my_procedure1(adjacency):
    N = len(adjacency)
    return [(i + 1, j + 1) for i in range(N) for j in range(N) if adjacency[i, j] > 0]


# %%
ll.teach.exercises.lesson01.check_procedure1(my_procedure1)

# %% [markdown]
# A common slip is to write each edge as the arrow $(j, i)$ instead of (listener, neighbour):
# the check names it.

# %% tags=["solution", "slip"]
ll.teach.exercises.lesson01.check_procedure1(
    lambda adjacency: [(j, i) for i, j in my_procedure1(adjacency)])

# %% [markdown]
# **Exercise 01.3** (2 points). `edge_laplacians(adjacency)` returns the stack of $L_k$, an
# array of shape $(r, N, N)$, edge $k$ in the order of Procedure 1.

# %% tags=["answer"]
my_edge_laplacians = None

# %% tags=["solution"]
def my_edge_laplacians(adjacency):
    N = len(adjacency)
    stack = []
    for i, j in [(i, j) for i in range(N) for j in range(N) if adjacency[i, j] > 0]:
        Lk = np.zeros((N, N))
        Lk[i, i], Lk[i, j] = adjacency[i, j], -adjacency[i, j]
        stack.append(Lk)
    return np.array(stack).reshape(len(stack), N, N)


# %%
ll.teach.exercises.lesson01.check_edge_laplacians(my_edge_laplacians)

# %% [markdown]
# **Exercise 01.4** (2 points). `roots(adjacency)` returns the roots, 1-based (a list, empty
# when there is no spanning tree). The check's graphs are any digraphs, with and without a
# spanning tree. (Hint: from a candidate root, follow the flow of information $j \to i$,
# i.e. the agents $i$ with $a_{ij} > 0$, until nothing new is reached.)

# %% tags=["answer"]
my_roots = None

# %% tags=["solution"]
def my_roots(adjacency):
    N, found = len(adjacency), []
    for root in range(N):
        reached, frontier = {root}, [root]
        while frontier:
            j = frontier.pop()
            for i in range(N):
                if adjacency[i, j] > 0 and i not in reached:   # i listens to j
                    reached.add(i)
                    frontier.append(i)
        if len(reached) == N:
            found.append(root + 1)
    return found


# %%
ll.teach.exercises.lesson01.check_roots(my_roots)
