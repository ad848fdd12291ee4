"""What the FMU host checks share: the single-sine lane change at 80 km/h, held over 10 ms
communication steps as a co-simulation host holds it, and `roadtrain simulate` of the same
staircase (each jump within 1 µs after its communication point) as the reference."""

import csv
import math
import os
import subprocess
import sys

import numpy as np

U = 80 / 3.6
STEP = 0.01
END = 10.0
POINTS = [k * STEP for k in range(int(round(END / STEP)) + 1)]
# The compared outputs and their tolerances: articulation angles [rad], positions [m].
COMPARED = {"phi1_rad": 1e-6, "phi2_rad": 1e-6, "unit0_x_m": 1e-3, "unit0_y_m": 1e-3,
            "unit2_x_m": 1e-3, "unit2_y_m": 1e-3}


def steer(t):
    """The single-sine lane change: 1.5° at 0.4 Hz from t = 1 s [rad]."""
    if 1.0 <= t <= 1.0 + 1 / 0.4:
        return math.radians(1.5) * math.sin(2 * math.pi * 0.4 * (t - 1.0))
    return 0.0


def reference(roadtrain, out):
    """`roadtrain simulate` of the held staircase the FMU sees: its columns by name."""
    table = os.path.join(out, "staircase.csv")
    with open(table, "w") as f:
        f.write("t_s,steer_rad\n")
        for k, t in enumerate(POINTS[:-1]):
            a = steer(t)
            f.write(f"{t if k == 0 else t + 1e-6!r},{a!r}\n{t + STEP!r},{a!r}\n")
    path = os.path.join(out, "reference.csv")
    subprocess.run(
        [roadtrain, "simulate", "--steer", f"file:{table}", "--speed", "80", "--duration",
         str(END), "--out", path], check=True, capture_output=True)
    return read_csv(path)


def read_csv(path):
    """A CSV of numbers with a header: its columns by name."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def pack(roadtrain, out, version):
    """The default vehicle packed as an FMI `version` co-simulation FMU in `out`."""
    fmu = os.path.join(out, f"ems-fmi{version}.fmu")
    subprocess.run([roadtrain, "fmu", "--fmi", str(version), "--out", fmu], check=True,
                   capture_output=True)
    return fmu


def compare(name, times, results, ref, report, failures):
    """Each compared output of a host's run against the reference, at the host's times; the
    largest differences by output."""
    errors = {}
    for col, tol in COMPARED.items():
        ours = np.interp(times, ref["t_s"], ref[col])
        err = float(np.max(np.abs(np.asarray(results[col]) - ours)))
        errors[col] = err
        report.append(f"{name}: {col} largest difference from simulate {err:.3e} "
                      f"(tolerance {tol:g})")
        if not err < tol:
            failures.append(f"{name}: {col} differs by {err} > {tol}")
    return errors


SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def sci(x):
    """`x` as docs/cosimulation.md prints it: two figures, `5.9·10⁻⁸`."""
    mantissa, exponent = f"{x:.1e}".split("e")
    return f"{mantissa}·10{str(int(exponent)).translate(SUPERSCRIPT)}"


def doc_figures(row, errors):
    """What the row of docs/cosimulation.md's validation table that names `row` must say of
    the largest differences `errors`: φ1, φ2 and the positions."""
    position = max(v for k, v in errors.items() if k.endswith("_m"))
    return (f"φ1 {sci(errors['phi1_rad'])} rad, φ2 {sci(errors['phi2_rad'])} rad, "
            f"positions {sci(position)} m")


def repo_file(name):
    """The path of the repository's file `name` (`README.md`, `docs/cosimulation.md`)."""
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", name)


def repo_text(name):
    """The repository's file `name` with its runs of white space as single spaces, so a
    figure's sentence is found however its lines wrap."""
    with open(repo_file(name)) as f:
        return " ".join(f.read().split())


def check_doc(row, errors, failures):
    """The docs' figures for `row` are the ones measured now (every figure in the docs that
    the program computes is checked)."""
    with open(repo_file("docs/cosimulation.md")) as f:
        lines = [line for line in f if line.startswith("|") and row in line]
    want = doc_figures(row, errors)
    if len(lines) != 1 or want not in lines[0]:
        failures.append(f"docs/cosimulation.md, the row of {row!r}, must say {want!r}: "
                        f"{lines}")


def finish(report, failures, passed):
    """Prints the report, then the failures and exits with status 1, or says `passed`."""
    print("\n".join(report))
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        sys.exit(1)
    print(passed)
