"""The Model Exchange FMUs under fmpy's CVODE (run by .ci/run in a venv): the host's solver
integrates the continuous states, the FMU gives derivatives, event indicators, time events
and the event update. Each FMU drives a catalogue manoeuvre packed inside (`roadtrain fmu
--kind me --manoeuvre ID`), and `roadtrain simulate` of the same manoeuvre at a tight
tolerance is the reference:

1. the PBS lane change (calibrate=0, its path follower steering): articulation angles within
   1e-6 rad;
2. the PBS low-speed turn: the units' positions within 1 cm;
3. braking hard in a turn with ABS (0.7 g; the brake program's breakpoints and the ABS's
   100 Hz samples time events, wheel lift and the stop state events):
   positions within 1 mm, the articulation within 1e-6 rad, and the same end time;
4. stopping and reversing, the direction change at rest a step event: positions and the
   speed within 1 cm and 1 cm/s;
5. the launch from rest through the gears (the wheels held at rest until their torque turns
   them, the clutch's lock-up and every shift state events): the distance within 1 mm, the
   speed within 0.1 mm/s;

for FMI 2 and FMI 3, and docs/cosimulation.md's figures are the ones measured.

Usage: python me_check.py ROADTRAIN_BINARY OUT_DIR
"""

import os
import subprocess
import sys
import time

import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from lane_change import finish, read_csv, repo_text, sci

roadtrain, out = sys.argv[1], sys.argv[2]
os.makedirs(out, exist_ok=True)
failures, report = [], []

# Manoeuvre, its settings, the compared outputs with tolerances, the sample interval [s].
CASES = [
    ("pbs-lane-change", ["calibrate=0"], {"phi1_rad": 1e-6, "phi2_rad": 1e-6}, 0.05),
    ("pbs-low-speed-turn", [], {"unit0_x_m": 0.01, "unit0_y_m": 0.01, "unit2_x_m": 0.01,
                                "unit2_y_m": 0.01}, 0.1),
    ("brake-in-turn", ["abs=1", "decel_g=0.7"], {"unit0_x_m": 1e-3, "unit0_y_m": 1e-3,
                                                "phi1_rad": 1e-6}, 0.1),
    ("stop-and-reverse", [], {"unit0_x_m": 0.01, "unit0_vx_m_s": 0.01}, 0.1),
    ("acceleration", [], {"unit0_x_m": 1e-3, "unit0_vx_m_s": 1e-4}, 0.1),
]


def reference(manoeuvre, sets, dt):
    """`roadtrain simulate` of the manoeuvre, DP5 at rtol 1e-10."""
    path = os.path.join(out, f"{manoeuvre}.csv")
    args = [roadtrain, "simulate", "--manoeuvre", manoeuvre, "--method", "dp5", "--rtol",
            "1e-10", "--atol", "1e-12", "--dt", str(dt), "--out", path]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True, capture_output=True)
    return read_csv(path)


def pack(manoeuvre, sets, version):
    """The default vehicle driving `manoeuvre`, packed as an FMI `version` ME FMU."""
    fmu = os.path.join(out, f"{manoeuvre}-me-fmi{version}.fmu")
    args = [roadtrain, "fmu", "--fmi", str(version), "--kind", "me", "--platform", "linux64",
            "--manoeuvre", manoeuvre, "--out", fmu]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True, capture_output=True)
    return fmu


def short(x):
    """`x` as docs/validation.md prints it: `2.4e-9`."""
    return f"{x:.1e}".replace("e-0", "e-")


figures = {}
for manoeuvre, sets, compared, dt in CASES:
    ref = reference(manoeuvre, sets, dt)
    for version in (2, 3):
        fmu = pack(manoeuvre, sets, version)
        problems = validate_fmu(fmu)
        if problems:
            failures.append(f"{manoeuvre}, FMI {version}: validation: {problems}")
        started = time.perf_counter()
        result = simulate_fmu(fmu, fmi_type="ModelExchange", solver="CVode",
                              relative_tolerance=1e-9, output_interval=dt,
                              output=list(compared), stop_time=float(ref["t_s"][-1]))
        seconds = time.perf_counter() - started
        name = f"{manoeuvre}, FMI {version}"
        if abs(result["time"][-1] - ref["t_s"][-1]) > 1e-9:
            failures.append(f"{name}: ended at {result['time'][-1]} s, simulate at "
                            f"{ref['t_s'][-1]} s")
        # At the reference's own samples only: fmpy records events between them, where the
        # reference would be interpolated.
        times = np.asarray(result["time"])
        index = np.searchsorted(ref["t_s"], times).clip(0, len(ref["t_s"]) - 1)
        on = np.abs(ref["t_s"][index] - times) < 1e-9
        if on.sum() < len(ref["t_s"]) - 1:
            failures.append(f"{name}: {on.sum()} samples at the reference's times of "
                            f"{len(ref['t_s'])}")
        for col, tol in compared.items():
            err = float(np.max(np.abs(np.asarray(result[col])[on] - ref[col][index[on]])))
            figures[(manoeuvre, version, col)] = err
            report.append(f"{name}: CVODE at rtol 1e-9, {col} within {err:.2e} of simulate "
                          f"(tolerance {tol:g}); {seconds:.1f} s")
            if not err < tol:
                failures.append(f"{name}: {col} differs by {err} > {tol}")

# The docs' figures: the largest difference of each case over both versions.
text = repo_text("docs/cosimulation.md")
for manoeuvre, _, compared, _ in CASES:
    worst = max(v for (m, _, _), v in figures.items() if m == manoeuvre)
    unit = {"pbs-lane-change": "rad", "pbs-low-speed-turn": "m"}.get(manoeuvre)
    if unit is None:
        continue
    want = f"`{manoeuvre}` within {sci(worst)} {unit}"
    report.append(f"docs: {want}")
    if want not in text:
        failures.append(f"docs/cosimulation.md must say {want!r}")

# docs/validation.md's row: the lane change's and the turn's figures.
lc = max(v for (m, _, _), v in figures.items() if m == "pbs-lane-change")
turn = max(v for (m, _, _), v in figures.items() if m == "pbs-low-speed-turn")
want = f"{short(lc)} rad; {short(turn)} m; passes"
rows = repo_text("docs/validation.md").split("| fmpy's CVODE")[1:2]
report.append(f"docs/validation.md: {want}")
if not rows or want not in rows[0][:700]:
    failures.append(f"docs/validation.md, the row of fmpy's CVODE, must say {want!r}")

# README's figure: the lane change under CVODE.
want = f"fmpy's CVODE integrates it within {sci(lc)} rad"
report.append(f"README: {want}")
if want not in repo_text("README.md"):
    failures.append(f"README.md must say {want!r}")

finish(report, failures, "Model Exchange under CVODE: passed")
