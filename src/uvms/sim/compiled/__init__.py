"""The compiled engine: the whole closed loop (plant, both controllers, log) in numba.

``uvms.simulate(scenario, engine="compiled")`` runs here; ``engine="auto"`` (the default)
comes here whenever :func:`unsupported_option` finds nothing, else runs the Python engine,
which stays the readable reference. Kernels are compiled on first use and cached on disk
(``cache=True``), so later processes load them instead of compiling.
"""

from uvms.sim.compiled.engine import ENGINES, resolve_engine, simulate_compiled, unsupported_option

__all__ = ["ENGINES", "resolve_engine", "simulate_compiled", "unsupported_option"]
