"""beamjump's own FE model: Hermite-cubic beam on a Winkler foundation, Newmark, moving
loads, eigen-analysis. Depends on ``cases`` only and never on ``analytic``."""
