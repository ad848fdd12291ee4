"""The assessment and the linear stability study, as `roadtrain assess` and
`roadtrain stability` run them; `.write(dir)` writes the same files with the same code."""

from __future__ import annotations

import io
import json
import os
from typing import Any, Dict, Iterable, Optional

from . import _native
from ._native import Vehicle
from .runs import Run


class Assessment:
    """A finished assessment: `.summary` (summary.json as a dict), `.measures` (a DataFrame,
    one row per measure), `.runs` (name → Run), `.table` (the CLI's text), `.write(dir)`."""

    def __init__(self, native: Any) -> None:
        self._native = native
        self._summary: Optional[Dict[str, Any]] = None
        self._runs: Optional[Dict[str, Run]] = None

    @property
    def summary(self) -> Dict[str, Any]:
        """summary.json as a dict (`docs/summary.schema.json`): `summary["measures"]["lssp"]
        ["value"]`, the verdicts, the runs' stop reasons, the vehicle file and its hash."""
        if self._summary is None:
            self._summary = json.loads(self._native.summary_json())
        return self._summary

    @property
    def measures(self) -> Any:
        """The measures as a pandas DataFrame indexed by measure ID, in the report's order:
        name, value, unit, limit, level, pass, status (measured, did_not_complete, …), why,
        bound, limit_source, manoeuvre."""
        import pandas as pd

        rows = []
        for mid in self._native.measure_ids():
            m = self.summary["measures"][mid]
            rows.append({"id": mid, **{k: m[k] for k in (
                "name", "value", "unit", "limit", "level", "pass", "status", "why",
                "bound", "limit_source", "manoeuvre")}})
        return pd.DataFrame(rows).set_index("id")

    @property
    def runs(self) -> Dict[str, Run]:
        """The manoeuvres' runs by name (`pbs-lane-change`, `pulse-steer`, …; `-left`/`-right` appended when both directions ran), as summary.json names
        them."""
        if self._runs is None:
            self._runs = {n: Run(self._native.run(n)) for n in self._native.run_names()}
        return self._runs

    @property
    def complete(self) -> bool:
        """Whether every manoeuvre completed (else some measures have no value)."""
        return self._native.complete

    @property
    def table(self) -> str:
        """The measures table as `roadtrain assess` prints it."""
        return self._native.table()

    def write(self, directory: "os.PathLike[str] | str") -> None:
        """Writes every file of `roadtrain assess` (summary.json, report.html, time histories,
        swept paths, stability files) into `directory`, swapped in whole."""
        self._native.write(os.fspath(directory))

    def __repr__(self) -> str:
        return f"Assessment({self.summary['vehicle']!r}, complete={self.complete})"


def assess(
    vehicle: Vehicle,
    *,
    rules: Optional[str] = None,
    level: Optional[int] = None,
    mu: Optional[float] = None,
    direction: Optional[str] = None,
) -> Assessment:
    """Assesses `vehicle` as `roadtrain assess` does (same settings, same defaults): rules
    `pbs` (default), `nordic-draft` or `eu`; PBS `level` 1–4; road friction `mu`; `direction`
    left (default), right or both. Runs in parallel with the GIL released."""
    return Assessment(
        _native.assess(vehicle, rules=rules, level=level, mu=mu, direction=direction)
    )


class Stability:
    """A linear stability study: `.summary` (stability.json), `.eigenvalues` (DataFrame of
    eigenvalues.csv), `.table`, `.write(dir)`."""

    def __init__(self, native: Any) -> None:
        self._native = native

    @property
    def summary(self) -> Dict[str, Any]:
        """stability.json as a dict: critical speed, least damping at 80/88/100 km/h, RWA peaks
        (CoG to CoG and referred to the steer axle), steady-state gains."""
        return json.loads(self._native.summary_json())

    @property
    def eigenvalues(self) -> Any:
        """eigenvalues.csv as a DataFrame: one row per mode per speed (real part [1/s],
        imaginary part [rad/s], frequency [Hz], damping, the dominant joint and states)."""
        import pandas as pd

        return pd.read_csv(io.StringIO(self._native.eigenvalues_csv()),
                           engine="python")

    @property
    def table(self) -> str:
        """The table `roadtrain stability` prints."""
        return self._native.table()

    def write(self, directory: "os.PathLike[str] | str") -> None:
        """Writes every file of `roadtrain stability` into `directory`, swapped in whole."""
        self._native.write(os.fspath(directory))


def stability(
    vehicle: Vehicle,
    speeds_kmh: Iterable[float] = tuple(range(20, 141, 5)),
    *,
    response_speed_kmh: float = 80.0,
    ay_m_s2: float = 0.0,
) -> Stability:
    """The linearised study of `roadtrain stability`: the modes at each of `speeds_kmh`
    (default 20–140 km/h in 5 km/h steps, as the CLI), the frequency response at `response_speed_kmh`,
    about straight running (`ay_m_s2 = 0`) or a steady turn at that lateral acceleration."""
    return Stability(
        _native.stability(
            vehicle,
            [float(v) for v in speeds_kmh],
            response_speed_kmh=float(response_speed_kmh),
            ay_m_s2=float(ay_m_s2),
        )
    )
