# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 00 · Start here
#
# **The paper.** R. Bhusal and K. Subbarao, *Consensus Control of Linear Multi-Agent Systems with
# Non-uniform Time-varying Communication Delays* (manuscript, The University of Texas at
# Arlington; [references](../docs/references.md#the-paper)).
#
# | | |
# |---|---|
# | **You will** | know what the paper claims and how the seven lessons check it; use the one sign convention of the course; read a Laplacian and a hypothesis report |
# | **You need** | linear algebra (eigenvalues, Kronecker products), linear ODEs $\dot x = Ax$ and what "Hurwitz" means, a little Python and numpy |
# | **Time** | about 30 minutes (20 reading and running, 10 for the two warm-up exercises) |
#
# $N$ identical agents $\dot x_i = A x_i + B u_i$ exchange *relative* states over a directed
# graph. The message from agent $j$ to agent $i$ arrives with its own delay $\tau_{ij}(t)$,
# which changes with time. Reaching agreement over a network with delays is a classical
# problem ([Olfati-Saber & Murray 2004](../docs/references.md#olfati-saber-and-murray-2004)
# solved it for single integrators and one uniform delay); the paper claims:
#
# 1. **Procedure 1** numbers the edges $k = 1, \dots, r$, so that each edge carries one delay
#    $\tau_k(t)$ and one per-edge Laplacian $L_k$ with $\sum_k L_k = L$.
# 2. **Lemma 1**: with the relative states $z_i = x_1 - x_{i+1}$, consensus follows from the
#    stability of
#    $\dot z = (I_{N-1}\otimes A) z - \sum_k (\bar L_k \otimes BK)\, z(t-\tau_k(t))$,
#    $\bar L_k = U L_k W$ (eq. (7)).
# 3. **Theorem 1**: an LMI (from a Lyapunov–Krasovskii functional) which, when feasible,
#    certifies consensus for every delay with $0 \le \tau_k(t) \le \bar\tau_k$ and
#    $\dot\tau_k(t) \le \mu_k < 1$ (eq. (8)).
# 4. **A numerical example** with three agents for which it reports the delay bounds
#    $\bar\tau = (0.29, 0.18, 0.18)$.
#
# These lessons check every one of these claims *with numbers computed in front of you*.
# Some hold, some do not: the printed example violates the paper's own hypotheses, and one
# step of the proof of Theorem 1 has a gap. We show both, and repair them.

# %% [markdown]
# ## How to run the lessons
#
# From the project folder, `python3 tasks.py lab` sets everything up and opens JupyterLab here;
# `python3 tasks.py test` runs every test, including every notebook. Run the cells of a lesson
# from the top (*Run → Run All Cells*). Cells that state a result also `assert` it, so a lesson
# that runs to the end has checked its own claims.
#
# ## The map of the lessons
#
# | lesson | what it covers | time |
# |---|---|---|
# | `00_start_here` | this page: claims, convention, symbols | 30 min |
# | `01_graphs_and_laplacians` | directed graphs, Laplacians, spanning trees, Procedure 1, the $L_k$ | 60 min |
# | `02_protocol_and_lemma1` | the protocol, Kronecker products, Lemma 1, the zero-delay modes, a gain that works for every mode | 75 min |
# | `03_integral_inequalities` | Lemmas 2 and 3 (Jensen and its split form), on real functions | 60 min |
# | `04_theorem1_lmi` | the Lyapunov–Krasovskii theorem, the functional differentiated term by term, the LMI block by block, the common Lyapunov matrix | 120 min |
# | `05_numerical_example` | the characteristic equation of a delay system; the example as printed, the alternative reading, a repaired gain; the slider demo | 90 min |
# | `06_beyond_the_paper` | certified vs exact regions, the $I\otimes P$ restriction, a counterexample to the LMI as printed (the proof gap), the effect of $\mu$ | 75 min |
# | `07_closing_the_gap` | certificates beyond Jensen (Wirtinger, Bessel–Legendre), their price, the $I\otimes X$ wall, a gain designed for delay, and where the truth lies for delays that move (Floquet multipliers, a falsifier) | 100 min |
#
# **Exercises.** Every lesson has exercises that check your answer: a verdict, a hint
# (never the answer) and a score. Replace `None` in the cell below the question, run it and
# the next cell. In the *instructor edition* (these notebooks as committed) a worked
# solution sits between the two; the *student edition* (`python3 tasks.py student`) leaves
# the solutions out.

# %% [markdown]
# ## One sign convention, everywhere
#
# The paper mixes two signs: its protocol (eq. (4)) and global dynamics (eq. (6)) carry `+`,
# while Theorem 1, the proof of Lemma 1 and the sentence "$K$ such that $A-BK$ is Hurwitz"
# carry `−`. `lessonlib` uses the `−` form, the one Theorem 1 is written in:
#
# $$u_i(t) = K \sum_j a_{ij}\,\big(x_j(t-\tau_{ij}(t)) - x_i(t-\tau_{ij}(t))\big),
# \qquad
# \dot x(t) = (I_N\otimes A)\,x(t) - \sum_{k=1}^r (L_k\otimes BK)\,x(t-\tau_k(t)).$$
#
# **The protocol exactly as printed in the paper is this one with $K$ replaced by $-K$.**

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

example = ll.examples.paper()   # the numerical example, exactly as printed
system = example.system
system

# %% [markdown]
# ## The paper's symbols and their names in `lessonlib`
#
# | paper | `lessonlib` |
# |---|---|
# | $A, B, K$ | `system.A`, `system.B`, `system.K` |
# | $\mathcal A = [a_{ij}]$ ($a_{ij}>0$: agent $i$ listens to agent $j$) | `system.adjacency` |
# | $N$, $n$, $m$, $r$ (agents, states, inputs, edges) | `system.N`, `system.n`, `system.m`, `system.r` |
# | edge $k = (i, j)$ of Procedure 1 | `system.edges[k-1]` (0-based agents) |
# | $L$, $L_k$ | `system.laplacian`, `system.edge_laplacians[k-1]` |
# | $U$, $W$, $\bar L_k = U L_k W$ | `system.U`, `system.W`, `system.reduced_laplacians[k-1]` |
# | eq. (6): $\dot x = A_0 x + \sum_k A_k x(t-\tau_k)$ | `system.global_system.A0`, `.Ak` |
# | Lemma 1: the $z$-system, eq. (7) | `system.relative_system.A0`, `.Ak` |
# | $\bar\tau_k$, $\mu_k$ | `taubar`, `mu` |
# | $\Pi$, $\xi$, $\Gamma$ of Theorem 1 | `Pi`, `xi`, `Gamma` |
#
# Agents are numbered $1..N$ in every message and figure, as in the paper, and $0..N-1$ in
# Python indexing. A longer list of symbols and terms is in
# [the glossary](../docs/glossary.md).
#
# **Equation numbers** in the lessons are those printed in the paper, counted in order
# through its LaTeX source: (1) Lemma 2, (2) Lemma 3, (3) the agents, (4) the protocol, (5) one
# agent's closed loop, (6) the global dynamics, (7) Lemma 1's $z$-system, (8) the LMI of
# Theorem 1, (9) $\Gamma$, (10) $\xi$, (11)–(12) $\Pi$, (13)–(14) the Lyapunov–Krasovskii
# functional, (15)–(17) its derivative, (18)–(19) the lemmas applied, (20) the final bound,
# (21)–(22) the example's $A, B$ and $L$, (23) $z = (U\otimes I_n)\,x$.

# %%
print("edges (i listens to j), 1-based:", [(i + 1, j + 1) for i, j in system.edges])
print("L =\n", system.laplacian)
assert np.array_equal(system.edge_laplacians.sum(axis=0), system.laplacian)

# %% [markdown]
# ## A first computed fact
#
# The paper states that its gain makes $A - BK$ Hurwitz. `lessonlib.hypotheses.report`
# checks that, and the other hypotheses, with the numbers behind each verdict. Three terms in
# it are defined later: the **modes** $A - \lambda_i BK$, one per nonzero eigenvalue
# $\lambda_i$ of the Laplacian, whose stability is consensus without delay (lesson 02); a
# **common Lyapunov matrix** $P$, one matrix that proves every mode stable at once, which
# Theorem 1's $I \otimes P$ structure needs (lesson 04); and the **LMI margin**, how far a
# linear matrix inequality is from failing, the number a solver maximises (lesson 04). The
# [glossary](../docs/glossary.md) has them all.

# %%
report = ll.hypotheses.report(system)
report

# %%
# The printed data fail the paper's own hypothesis, and there is no consensus even without delay.
assert not report["feedback_hurwitz"].holds
assert not report["zero_delay_consensus"].holds
print(report["feedback_hurwitz"].sentence)

# %% [markdown]
# So no delay bound can be certified from the printed data, and the reported
# $\bar\tau = (0.29, 0.18, 0.18)$ cannot be reproduced from them. Lesson `05` shows this in
# full, and two readings of the example that *can* be computed with.

# %% [markdown]
# ## Two warm-up exercises
#
# Replace `None`, run the cell and the check below it: it says whether you are right and,
# if not, what kind of mistake it is (never the answer), and gives a score.
#
# **Exercise 00.1** (2 points). The Laplacian of a weighted 3-agent graph is below. Recover
# its adjacency matrix $\mathcal A = [a_{ij}]$ (remember $L = \mathcal D - \mathcal A$, and
# that $a_{ij} > 0$ means "agent $i$ listens to agent $j$").

# %%
L_given = ll.teach.exercises.lesson00.GIVEN_LAPLACIAN
L_given

# %% tags=["answer"]
my_adjacency = None

# %% [markdown] tags=["solution"]
# *Solution.* Off the diagonal $l_{ij} = -a_{ij}$; the diagonal of $L$ holds the in-degrees
# $d_i = \sum_j a_{ij}$, and the diagonal of $\mathcal A$ is zero. So agent 1 listens to
# agent 2 (weight 1), agent 2 to agent 3 (weight 2) and agent 3 to agent 1 (weight 1/2): a
# weighted directed ring.

# %% tags=["solution"]
my_adjacency = np.diag(np.diag(L_given)) - L_given

# %%
ll.teach.exercises.lesson00.check_adjacency_from_laplacian(my_adjacency)

# %% [markdown]
# **Exercise 00.2** (2 points). The "alternative reading" of the example
# (`ll.examples.paper_alternative()`, lesson 05) takes $B = [0, 1]^T$ and the sign of the
# protocol as printed. Which of the paper's hypotheses fail for it? Give a list of the
# report's names, e.g. `["stabilizable"]`. (One point off for each name too many or missing.)

# %%
alternative = ll.examples.paper_alternative().system

# %% tags=["answer"]
my_failed = None

# %% [markdown] tags=["solution"]
# *Solution.* Compute the report and read every row: the graph is the paper's, so "strongly
# connected" fails again, and so does the common Lyapunov matrix, while $A - BK$ is now
# Hurwitz and consensus holds without delay. (Lesson 04 shows what the missing common
# Lyapunov matrix costs: the printed $I \otimes P$ form of Theorem 1 certifies nothing.)

# %% tags=["solution"]
alternative_report = ll.hypotheses.report(alternative)
my_failed = [name for name, check in alternative_report.items() if not check.holds]
assert alternative_report["feedback_hurwitz"].holds
alternative_report

# %%
ll.teach.exercises.lesson00.check_failed_hypotheses(my_failed)
