# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Theorem 1, live: which delay bounds does the LMI certify?
#
# Move a delay bound τ̄ₖ or a rate bound μₖ: the LMI of eq. (8) is solved and checked with
# numpy at once. The repaired example (the printed data with an LQR consensus gain), as in
# lesson 04.

# %%
import lessonlib as ll

ll.teach.demos.theorem1_demo().for_projector()
