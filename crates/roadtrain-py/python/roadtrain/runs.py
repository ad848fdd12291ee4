"""A run's results and `simulate`, the open-loop and manoeuvre runs of `roadtrain simulate`."""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import Vehicle


class Run:
    """A finished run: `run.columns`, `run["phi1_rad"]` (numpy), `run.to_pandas()`,
    `run.events`, `run.stop_reason`."""

    def __init__(self, native: Any) -> None:
        self._native = native
        self._cache: Dict[str, np.ndarray] = {}

    @property
    def columns(self) -> List[str]:
        """Column names, with their units in them, in the CSV's order."""
        return self._native.columns

    @property
    def units(self) -> Dict[str, str]:
        """Column name → SI unit."""
        return self._native.units

    def __getitem__(self, name: str) -> np.ndarray:
        """A column as a numpy array (read-only)."""
        if name not in self._cache:
            a = np.asarray(self._native.column(name), dtype=np.float64)
            a.setflags(write=False)
            self._cache[name] = a
        return self._cache[name]

    def __len__(self) -> int:
        return len(self._native)

    def to_pandas(self) -> Any:
        """Every column in a pandas DataFrame."""
        import pandas as pd

        return pd.DataFrame({c: self[c] for c in self.columns})

    @property
    def events(self) -> List[Dict[str, Any]]:
        """Events in time order, each {"time_s": …, "what": …}; the run's end included."""
        return self._native.events

    @property
    def stop_reason(self) -> str:
        """Why the run ended, in words."""
        return self._native.stop_reason

    @property
    def stop_time(self) -> float:
        """When it ended [s]."""
        return self._native.stop_time

    @property
    def completed(self) -> bool:
        """Whether it reached its end (a braking test: the standstill)."""
        return self._native.completed

    def __repr__(self) -> str:
        return f"Run({len(self)} samples, {len(self.columns)} columns, {self.stop_reason})"


Steer = Union[str, Tuple[Sequence[float], Sequence[float]]]


def simulate(
    vehicle: Vehicle,
    *,
    steer: Optional[Steer] = None,
    speed_kmh: Optional[float] = None,
    duration_s: Optional[float] = None,
    manoeuvre: Optional[str] = None,
    settings: Optional[Mapping[str, float]] = None,
    brake: Union[None, str, Sequence[str]] = None,
    mu: Optional[float] = None,
    inputs: Optional[Mapping[str, float]] = None,
    dt: float = 0.01,
    grade: Optional[str] = None,
    cross_slope: Optional[str] = None,
    powertrain: bool = False,
    abs: bool = False,
    roll: Optional[str] = None,
    wheels: Optional[str] = None,
) -> Run:
    """Runs `vehicle` as `roadtrain simulate` does.

    steer: a CLI steer spec ("sine:amp=2deg,freq=0.4Hz") or a pair (times [s], road-wheel
        angles [rad]) of arrays, linear between rows.
    speed_kmh, duration_s: the held speed and the run's length (without a manoeuvre).
    manoeuvre, settings: a catalogue manoeuvre and its parameters ({"speed_kmh": 88}).
    brake: a CLI brake spec or a list of them ("all:0.4g@2s/0.3s").
    mu: the road's peak friction (0.8: the dry road; every tyre realises its
        friction_coefficient × mu / 0.8).
    inputs: stepping-simulator channels held from t = 0 ({"wheel_truck_a1_l_mu_scale": 0.2}).
    dt: output interval [s].
    grade, cross_slope: as the CLI's --grade and --cross-slope: a percentage ("6", "-4%") or
        the path of a CSV profile (columns station_m, slope_pct).
    powertrain: drive through the vehicle file's engine, clutch and gearbox (--powertrain).
    abs: brake with anti-lock braking on the axles fitted with it (--abs).
    roll: the roll model, "quasi-static" or "dynamic" (--roll; default the manoeuvre's, else
        the vehicle file's): dynamic adds every roll body's roll and each roll group's LTR.
    wheels: the wheel model, "dynamic" or "quasi-static" (--wheels; default the vehicle
        file's): quasi-static wheels have no spin, each hub's slip solved from its torque
        balance (faster; refused where the run needs spin).
    """
    if steer is not None and not isinstance(steer, str):
        t, a = steer
        steer = (
            [float(x) for x in np.asarray(t, dtype=np.float64).ravel()],
            [float(x) for x in np.asarray(a, dtype=np.float64).ravel()],
        )
    if isinstance(brake, str):
        brake = [brake]
    return Run(
        _native.simulate(
            vehicle,
            steer=steer,
            speed_kmh=speed_kmh,
            duration_s=duration_s,
            manoeuvre=manoeuvre,
            settings=dict(settings) if settings is not None else None,
            brake=list(brake) if brake is not None else None,
            mu=mu,
            inputs=dict(inputs) if inputs is not None else None,
            dt=dt,
            grade=grade,
            cross_slope=cross_slope,
            powertrain=powertrain,
            abs=abs,
            roll=roll,
            wheels=wheels,
        )
    )
