"""
A force over a stiffness jump
=============================

Case study 2 (two UIC60 rails, 20 and 40 MN/m^2) under one force at 300 km/h: the deflection
when the force stands 1 m before the change and 8 m after it, by the exact global modes and by
the finite elements. The curves lie on top of each other; their difference is what the reports
measure. The FE run skips its own error estimate (``estimate=False``: the march again at twice
the step and on two coarser meshes), which a figure does not show.
"""
import matplotlib.pyplot as plt

import cases
from compare import methods

case = cases.load("case_study_2")
fig, ax = plt.subplots(figsize=(8, 3.5))
for name, style, options in (("global-modes", "k-", {}), ("fem", "r--", {"estimate": False})):
    res = methods.solve(case, name, v=83.333, positions=[-1.0, 8.0], **options)
    for w in res.w:
        ax.plot(res.x, -1e3 * w, style, lw=1.0, label=name)
ax.set_xlim(-30, 40)
ax.axvline(0.0, color="0.6", lw=0.8)
ax.set_xlabel("x from the stiffness change (m)")
ax.set_ylabel("-w (mm)")
handles, labels = ax.get_legend_handles_labels()
ax.legend(handles[::2], labels[::2], fontsize=7)
plt.show()
