"""roadtrain from Python: vehicles, runs with numpy/pandas results, the stepping simulator, the
assessment and stability study with the CLI's files, and sweeps — local or on a Dask cluster.

    import roadtrain
    ems = roadtrain.Vehicle.preset("ems-truck-dolly-semitrailer")
    run = roadtrain.simulate(ems, steer="single-sine:amp=1.5deg,freq=0.4Hz,start=1s",
                             speed_kmh=80, duration_s=10)
    run["phi2_rad"]          # numpy array
    run.to_pandas()          # DataFrame, one column per CSV column
    roadtrain.assess(ems).summary["measures"]["lssp"]["value"]
    roadtrain.sweep(ems, vary={"units.semitrailer.cog_height_m": [1.8, 2.1]},
                    manoeuvre="pbs-lane-change")

docs/python.md has the whole API. Errors raise RoadtrainError (a ValueError) with the same
file, field and rule messages as the CLI.
"""

from __future__ import annotations

from typing import List

from . import _native
from ._native import RoadtrainError, Simulator, State, Vehicle
from .runs import Run, simulate
from .study import Assessment, Stability, assess, stability
from .sweeps import sample, sweep

__version__ = _native.__version__
__all__ = [
    "Assessment",
    "Run",
    "RoadtrainError",
    "Simulator",
    "Stability",
    "State",
    "Vehicle",
    "assess",
    "presets",
    "sample",
    "simulate",
    "stability",
    "sweep",
]


def presets() -> List[str]:
    """The names of the shipped presets (`roadtrain presets` lists them with a summary)."""
    return _native.presets_list()
