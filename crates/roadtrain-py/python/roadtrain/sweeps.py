"""Sweeps and sampled designs: `sweep` runs a grid, a sensitivity study or a table of cases —
here, or on a Dask cluster's workers in batches — into the DataFrame of the CLI's sweep.csv;
`sample` draws a design (uniform or normal keys, Latin hypercube or random) from a seed."""

from __future__ import annotations

import math
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from . import _native
from ._native import RoadtrainError, Vehicle

Draw = Tuple[str, float, float]


def sample(
    draws: Mapping[str, Draw],
    n: int,
    *,
    seed: int = 1,
    design: str = "lhs",
) -> Any:
    """A sampled design as a DataFrame, one row per case, one column per key.

    draws: key → ("uniform", low, high) or ("normal", mean, sd), in the key's unit; keys as
        `roadtrain sweep` takes them ("units.semitrailer.cog_height_m").
    n: the number of cases; seed: the same seed gives the same design, bit for bit (and the
        same as `roadtrain sweep --sample N --seed S --design D` with the keys in this order).
    design: "lhs" (Latin hypercube: each key's n values one in each of n equally likely
        strata) or "random".
    """
    import pandas as pd

    spec = []
    for key, d in draws.items():
        if len(d) != 3:
            raise RoadtrainError(f"key `{key}`: a draw is (\"uniform\", low, high) or (\"normal\", mean, sd)")
        spec.append((key, str(d[0]), float(d[1]), float(d[2])))
    keys, rows = _native.sample_design(spec, int(n), seed=int(seed), design=design)
    return pd.DataFrame(rows, columns=keys)


def _run_batch(spec: Any, batch: List[Tuple[int, List[float]]]) -> List[Any]:
    """A Dask task: the rows of one batch of cases (the GIL released while they run)."""
    return _native.run_cases(spec, batch, False)


def _dask_threads(client: Any) -> int:
    """The number of threads of the cluster's workers (at least 1)."""
    try:
        return max(1, sum(client.nthreads().values()))
    except Exception:  # pragma: no cover - a client without nthreads()
        return 1


def sweep(
    vehicle: Vehicle,
    vary: Union[None, Mapping[str, Sequence[float]], Sequence[str]] = None,
    *,
    cases: Any = None,
    manoeuvre: Optional[str] = None,
    settings: Optional[Mapping[str, float]] = None,
    assess: bool = False,
    sensitivity: bool = False,
    client: Any = None,
    batch_size: Optional[int] = None,
) -> Any:
    """Runs a sweep of `vehicle` into a pandas DataFrame with the columns of `roadtrain
    sweep`'s sweep.csv: `case`, the keys, `status`, `stops`, `events`, then the measures
    (units in the names; NaN where a case has no value).

    vary: key → values, every combination a case (a grid); with `sensitivity=True`, a list
        of keys, each run at −10 % and +10 % of its value one at a time.
    cases: instead of `vary`, a DataFrame (or mapping of columns) of cases, one column per
        key — e.g. `sample(...)`.
    manoeuvre, settings: the catalogue manoeuvre each case runs, and its parameters; or
        assess=True for the whole assessment per case.
    client: a `distributed.Client`: the cases go to the cluster's workers in batches of
        `batch_size` (default: about four batches per worker thread) and the rows are
        gathered; the table is the same, bit for bit, as without a client.
    """
    import pandas as pd

    if (manoeuvre is None) == (not assess):
        raise RoadtrainError("give manoeuvre= or assess=True (one of them)")
    if assess and settings:
        raise RoadtrainError("settings apply to a manoeuvre, not to assess=True")
    job: Dict[str, Any] = {
        "manoeuvre": manoeuvre,
        "settings": [(k, float(v)) for k, v in (settings or {}).items()],
    }
    if cases is not None:
        if vary is not None or sensitivity:
            raise RoadtrainError("give cases= or vary=, not both")
        table = pd.DataFrame(cases)
        keys = [str(c) for c in table.columns]
        rows = [[float(x) for x in r] for r in table.itertuples(index=False, name=None)]
        plan = _native.SweepPlan(vehicle, keys, listed=rows, **job)
    elif sensitivity:
        keys = list(vary.keys()) if isinstance(vary, Mapping) else list(vary or [])
        plan = _native.SweepPlan(vehicle, keys, sensitivity=True, **job)
    else:
        if not isinstance(vary, Mapping) or not vary:
            raise RoadtrainError("vary: a mapping of key → values (or give cases=)")
        keys = list(vary.keys())
        grid = [[float(x) for x in vary[k]] for k in keys]
        plan = _native.SweepPlan(vehicle, keys, grid=grid, **job)

    if client is None:
        rows_out = plan.run_all()
    else:
        n = plan.n_cases
        size = batch_size or max(1, math.ceil(n / (4 * _dask_threads(client))))
        spec = client.scatter(plan.spec(), broadcast=True)
        futures = [
            client.submit(_run_batch, spec, plan.batch(start, start + size), pure=False)
            for start in range(0, n, size)
        ]
        rows_out = [r for batch in client.gather(futures) for r in batch]

    columns = {}
    for name, kind, values in plan.table(rows_out):
        if kind == "int":
            columns[name] = pd.array(values, dtype="int64")
        elif kind == "float":
            columns[name] = pd.array([math.nan if v is None else v for v in values], dtype="float64")
        else:
            columns[name] = pd.array(values, dtype="object")
    return pd.DataFrame(columns)
