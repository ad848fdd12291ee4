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

import threading
from typing import Any, List

from . import _native
from ._native import RoadtrainError, State, Vehicle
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


class Simulator:
    """The stepping simulator (docs/cosimulation.md): `Simulator(vehicle, initial_speed_m_s,
    mu_scale, roll, wheels)` (roll: "quasi-static" or "dynamic"; wheels: "dynamic" or
    "quasi-static"; each by default the vehicle file's), then `set_inputs`, `advance_to`,
    `step`, `outputs`, `save` and `restore`.

    A simulator belongs to the thread that made it: used from another, it raises
    RoadtrainError (the native object would abort with a PanicException, which `except
    Exception` does not catch). Make one simulator per thread.
    """

    __slots__ = ("_native", "_thread")

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        object.__setattr__(self, "_native", _native.Simulator(*args, **kwargs))
        object.__setattr__(self, "_thread", threading.get_ident())

    def _check(self) -> None:
        if threading.get_ident() != self._thread:
            raise RoadtrainError(
                "this Simulator was made by another thread and is used only by it: "
                "make one simulator per thread")

    def __getattr__(self, name: str) -> Any:
        self._check()
        attr = getattr(self._native, name)
        if not callable(attr):
            return attr

        def call(*args: Any, **kwargs: Any) -> Any:
            self._check()
            return attr(*args, **kwargs)

        call.__name__ = name
        call.__doc__ = attr.__doc__
        return call

    def __repr__(self) -> str:
        return "Simulator()" if threading.get_ident() != self._thread else repr(self._native)


def presets() -> List[str]:
    """The names of the shipped presets (`roadtrain presets` lists them with a summary)."""
    return _native.presets_list()
