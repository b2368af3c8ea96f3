"""
A vehicle's contact force over a transition
===========================================

A wheel and its bogie mass on a Hertz spring (the bundled ``vehicle_case_study_2``) crossing
case study 2's stiffness change at 300 km/h, by the global modes: the force between wheel and
rail against the wheel's position, its weight dashed, away from the beam's ends (where the
pinned supports jolt the wheel as it enters and leaves). The run skips Richardson's second
march at twice the step (``richardson=False``), which only serves its own error estimate and
a correction far below the line's width.
"""
import matplotlib.pyplot as plt

import cases
from compare import methods

case = cases.load("vehicle_case_study_2")
res = methods.solve(case, "global-modes", v=83.333, positions=[0.0], points=201, richardson=False)
trace = res.vehicle
inside = abs(trace.x) <= 80.0
fig, ax = plt.subplots(figsize=(8, 3.5))
ax.plot(trace.x[inside], 1e-3 * trace.contact_force[inside], "k", lw=1.0)
ax.axhline(1e-3 * case.load.P, color="0.5", ls="--", lw=0.8)
ax.axvline(0.0, color="0.6", lw=0.8)
ax.set_xlabel("wheel position from the change (m)")
ax.set_ylabel("contact force (kN)")
plt.show()
