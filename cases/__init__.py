"""beamjump's problem vocabulary, case files and the result contract."""
from .load import bundled_names, from_dict, load
from .model import (SUPPORTS, Beam, Case, CaseError, Damping, Load, Run, Segment, Supports,
                    critical_velocity, load_wavenumber, winkler_beta)
from .result import RunResult

__all__ = ["SUPPORTS", "Beam", "Case", "CaseError", "Damping", "Load", "Run", "RunResult",
           "Segment", "Supports", "bundled_names", "critical_velocity", "from_dict", "load", "load_wavenumber",
           "winkler_beta"]
