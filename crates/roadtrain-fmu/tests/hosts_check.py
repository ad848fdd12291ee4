"""The FMUs in two more co-simulation hosts from PyPI (run by .ci/run in a venv), each driving
the lane change of lane_change.py at 10 ms steps and compared with `roadtrain simulate`
(articulation angles within 1e-6 rad, positions within 1 mm):

- libcosimpy, the Python face of the Open Simulation Platform's libcosim, on the FMI 2.0 FMU
  (libcosim loads FMI 1 and 2 only);
- ecospy, the Python face of Ecos (fmi4c inside), on the FMI 2.0 and the FMI 3.0 FMU.

Each host sets the initial speed as a start value and the steer input before every step, and
reads the outputs after it.

Usage: python hosts_check.py ROADTRAIN_BINARY OUT_DIR
"""

import os
import sys

import numpy as np
from fmpy import read_model_description

from lane_change import COMPARED, END, STEP, U, check_doc, compare, finish, pack, reference, \
    repo_text, sci, steer

roadtrain, out = sys.argv[1], sys.argv[2]
os.makedirs(out, exist_ok=True)
ref = reference(roadtrain, out)
failures, report = [], []
steps = int(round(END / STEP))
names = list(COMPARED)


def libcosim(fmu):
    """The lane change in libcosim: an execution of one slave, an override manipulator for
    the steer input, a last-value observer for the outputs."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    vr = {v.name: v.valueReference for v in read_model_description(fmu).modelVariables}
    execution = CosimExecution.from_step_size(step_size=int(round(STEP * 1e9)))
    slave = execution.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name="ems"))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    override = CosimManipulator.create_override()
    execution.add_manipulator(override)
    execution.real_initial_value(slave, vr["initial_speed_m_s"], U)
    times, rows = [], []
    for k in range(steps):
        override.slave_real_values(slave, [vr["steer_rad"]], [steer(k * STEP)])
        if not execution.step():
            raise RuntimeError(f"libcosim: step {k} failed")
        times.append((k + 1) * STEP)
        rows.append(observer.last_real_values(slave, [vr[n] for n in names]))
    return np.array(times), {n: np.array([r[i] for r in rows]) for i, n in enumerate(names)}


def ecos(fmu):
    """The lane change in Ecos: a structure of one model with a parameter set for the initial
    speed, the steer input set before each step."""
    from ecospy import EcosSimulation, EcosSimulationStructure

    structure = EcosSimulationStructure()
    structure.add_model("ems", fmu)
    structure.add_parameter_set("start", {"ems::initial_speed_m_s": U})
    times, rows = [], []
    with EcosSimulation(structure=structure, step_size=STEP) as sim:
        sim.init(parameter_set="start")
        for k in range(steps):
            sim.set_real("ems::steer_rad", steer(k * STEP))
            sim.step()
            times.append(sim.get_time())
            rows.append([sim.get_real(f"ems::{n}") for n in names])
        sim.terminate()
    return np.array(times), {n: np.array([r[i] for r in rows]) for i, n in enumerate(names)}


fmus = {version: pack(roadtrain, out, version) for version in (2, 3)}
largest_phi = 0.0
for name, host, version in [("libcosim, FMI 2", libcosim, 2), ("Ecos, FMI 2", ecos, 2),
                            ("Ecos, FMI 3", ecos, 3)]:
    times, results = host(fmus[version])
    if not (len(times) == steps and abs(times[-1] - END) < 1e-9):
        failures.append(f"{name}: ended at {times[-1] if len(times) else 0} s after "
                        f"{len(times)} steps, not at {END} s")
        continue
    report.append(f"{name}: {steps} steps of {STEP} s to {times[-1]:.6f} s")
    errors = compare(name, times, results, ref, report, failures)
    check_doc(name, errors, failures)
    largest_phi = max(largest_phi, errors["phi1_rad"], errors["phi2_rad"])

# README's figure for the hosts.
if f"within {sci(largest_phi)} rad of `simulate`" not in repo_text("README.md"):
    failures.append(f"README.md must say the hosts co-simulate within {sci(largest_phi)} rad")

finish(report, failures, "libcosim and Ecos checks passed")
