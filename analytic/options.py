"""Option declarations shared by the analytic methods (one wording per concept)."""
from cases import Option

# Output points along the whole beam: fine enough that linear interpolation between them
# stays below 1e-6 of the peak for the bundled cases' shortest wavelengths (~3 m / 0.2 m).
DEFAULT_POINTS = 4001
POINTS = Option("points", "int", DEFAULT_POINTS, "output points along the beam", minimum=2)
MODES_DOC = "number of modes (default: up to {factor:g} x the load wavenumber, at least 50)"
STATIC_CORRECTION = Option("static_correction", "bool", True,
                           "replace the retained modes' static part by the exact static deflection")
