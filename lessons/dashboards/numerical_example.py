# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # The numerical example: move the delays, watch the agents
#
# Per-edge delays τₖ (the paper's simulation values to start), the agents' trajectories, and
# three answers side by side: the simulation, Theorem 1 at τ̄ = τ, and the exact oracle for
# constant delays. The repaired example, as in lesson 05.

# %%
import lessonlib as ll

ll.teach.demos.example_demo().for_projector()
