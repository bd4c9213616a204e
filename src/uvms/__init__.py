"""uvms: coordinated position, orientation and force control of an arm on an ROV.

The two entry points: :func:`load_scenario` (a built-in name or a TOML file) and
:func:`simulate` (run it, get a :class:`~uvms.sim.Result`).
"""

__version__ = "0.1.0"

__all__ = ["__version__", "load_scenario", "simulate"]


def __getattr__(name: str):
    # lazy: importing uvms stays cheap (no Pinocchio, no SciPy) until these are used
    if name == "load_scenario":
        from uvms.scenarios import load_scenario

        return load_scenario
    if name == "simulate":
        from uvms.sim import simulate

        return simulate
    raise AttributeError(f"module 'uvms' has no attribute {name!r}")
