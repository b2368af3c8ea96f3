"""beamjump's problem vocabulary, case files, the method interface and the result contract."""
__version__ = "0.1.0"  # beamjump's, in one place (pyproject.toml reads it; CHANGELOG.md lists it)
from . import budget, ladder, resolution, train
from .load import bundled_names, from_dict, load
from .method import EnvelopeSolution, Method, NotApplicable, Option, ResolutionWarning, Solution
from .model import (CONSTRAINED, SUPPORTS, Beam, Case, CaseError, Damping, Load, Run, Segment, Supports,
                    critical_velocity, default_modes, default_step_bound, free_dofs, free_wave_frequency,
                    load_wavenumber, winkler_beta)
from .result import EnvelopeResult, RunResult, plain
from .train import Axle

__all__ = ["__version__", "Axle", "CONSTRAINED", "SUPPORTS", "Beam", "Case", "CaseError", "Damping", "EnvelopeResult",
           "EnvelopeSolution", "Load", "Method", "NotApplicable",
           "Option", "ResolutionWarning", "Run", "RunResult", "Segment", "Solution", "Supports", "bundled_names",
           "critical_velocity", "default_modes", "default_step_bound", "free_dofs", "free_wave_frequency",
           "from_dict", "ladder", "load", "load_wavenumber", "plain", "budget", "resolution", "train", "winkler_beta"]
