"""The FMUs as a user's tool sees them, with fmpy (run by .ci/run in a venv):

1. fmpy's validation of both FMUs reports no problem;
2. co-simulation of both with a tabulated lane-change steer input at 10 ms communication steps
   matches `roadtrain simulate` of the same input (the FMU holds each input over its step, so
   `simulate` gets the same staircase, each jump within 1 µs after the point): articulation
   angles within 1e-6 rad, positions within 1 mm;
3. get/set state: run to 5 s, save, run to 10 s, restore, run to 10 s again: identical;
4. a bad input value (NaN torque, steer beyond the lock, an unknown value reference) is
   refused with an error through the logger that names the channel, and the instance goes on;
5. the road parameters: on `grade_pct` = 4 with no input connected the FMU is `roadtrain
   simulate --grade 4` (positions within 1 mm); `abs` is a Boolean parameter;
6. backing: from 5 km/h with `reverse_speed_m_s` = 5 km/h the FMU stops, turns round and
   backs up at that speed (within 0.01 m/s after 30 s).

Usage: python fmpy_check.py ROADTRAIN_BINARY OUT_DIR
"""

import contextlib
import io
import os
import subprocess
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu, extract
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from lane_change import COMPARED as compared, END, POINTS as points, STEP, U, check_doc, \
    compare, finish, pack, read_csv, reference as lane_change_reference, steer

roadtrain, out = sys.argv[1], sys.argv[2]
os.makedirs(out, exist_ok=True)
reference = lane_change_reference(roadtrain, out)
graded_csv = os.path.join(out, "graded.csv")
subprocess.run([roadtrain, "simulate", "--speed", "80", "--duration", "6", "--grade", "4",
                "--out", graded_csv], check=True, capture_output=True)
graded = read_csv(graded_csv)
failures = []
report = []

for version in (2, 3):
    fmu = pack(roadtrain, out, version)
    problems = validate_fmu(fmu)
    report.append(f"FMI {version}: fmpy validation, {len(problems)} problems")
    if problems:
        failures.append(f"FMI {version}: validation: {problems}")

    signals = np.array([(t, steer(t)) for t in points],
                       dtype=[("time", np.float64), ("steer_rad", np.float64)])
    # fmpy warns once per input left unconnected (the torques, the friction scales): they
    # keep their start values, which leave the built-in behaviour alone.
    with contextlib.redirect_stdout(io.StringIO()) as said:
        result = simulate_fmu(fmu, start_time=0, stop_time=END, step_size=STEP,
                              output_interval=STEP, input=signals,
                              output=list(compared), start_values={"initial_speed_m_s": U})
    unconnected = said.getvalue().count("missing input")
    report.append(f"FMI {version}: co-simulation at {STEP} s steps, steer_rad connected, "
                  f"{unconnected} inputs at their start values")
    errors = compare(f"FMI {version}", result["time"], result, reference, report, failures)
    check_doc(f"fmpy, FMI {version}", errors, failures)

    # Save and restore.
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(fmu)
    messages = []

    def logger(*args):
        messages.append(" ".join(str(a.decode() if isinstance(a, bytes) else a)
                                 for a in args[-2:]))

    if version == 2:
        slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName="a")
        from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, \
            fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
        from fmpy import calloc, free
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(
            lambda c, name, status, category, message: logger(category, message))
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        slave.instantiate(callbacks=callbacks)
        slave.setupExperiment(startTime=0.0)
    else:
        from fmpy.fmi3 import fmi3LogMessageCallback
        slave = FMU3Slave(guid=md.guid, unzipDirectory=unzipped,
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName="a")
        slave.instantiate(logMessage=fmi3LogMessageCallback(
            lambda env, status, category, message: logger(category, message)))
    set_real = slave.setReal if version == 2 else slave.setFloat64
    get_real = slave.getReal if version == 2 else slave.getFloat64
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    watched = [vr[k] for k in compared]

    def run(t0, t1):
        t, values = t0, []
        while t < t1 - 1e-9:
            set_real([vr["steer_rad"]], [steer(t)])
            slave.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            t += STEP
            values.append(get_real(watched))
        return t, values

    t, _ = run(0.0, 5.0)
    state = slave.getFMUState() if version == 3 else slave.getFMUstate()
    _, first = run(t, 10.0)
    if version == 3:
        slave.setFMUState(state)
    else:
        slave.setFMUstate(state)
    _, again = run(t, 10.0)
    same = first == again
    report.append(f"FMI {version}: restored state from 5 s to 10 s: "
                  f"{'identical' if same else 'DIFFERENT'} ({len(first)} steps)")
    if not same:
        failures.append(f"FMI {version}: the restored run differs")

    # Bad inputs: refused, named, and the instance goes on.
    for name, value, words in [
        ("wheel_truck_a2_lo_brake_torque_n_m", float("nan"), "finite"),
        ("steer_rad", 1.0, "steering lock"),
    ]:
        messages.clear()
        try:
            set_real([vr[name]], [value])
            failures.append(f"FMI {version}: {name} = {value} was accepted")
        except Exception:
            said = " ".join(messages)
            ok = name in said and words in said
            report.append(f"FMI {version}: {name} = {value} refused: {said!r}")
            if not ok:
                failures.append(f"FMI {version}: the message for {name} does not name it: {said}")
    messages.clear()
    try:
        set_real([999999], [1.0])
        failures.append(f"FMI {version}: an unknown value reference was accepted")
    except Exception:
        report.append(f"FMI {version}: unknown value reference refused: {' '.join(messages)!r}")
    t, _ = run(t + len(again) * STEP, t + len(again) * STEP + 0.1)
    slave.terminate()
    # A careless host: the instance freed, then stepped and freed again through fmpy's
    # low-level functions. The FMU refuses the stale pointer (it crashed the host).
    free = slave.fmi2FreeInstance if version == 2 else slave.fmi3FreeInstance
    free(slave.component)
    try:
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
        failures.append(f"FMI {version}: a step after fmiFreeInstance was accepted")
    except Exception:
        report.append(f"FMI {version}: a step after fmiFreeInstance refused, the host alive")
    slave.freeInstance()
    report.append(f"FMI {version}: the instance freed twice, the host alive")

    # The road parameters.
    kinds = {v.name: (v.causality, v.type) for v in md.modelVariables}
    if kinds.get("abs") != ("parameter", "Boolean"):
        failures.append(f"FMI {version}: abs is {kinds.get('abs')}, not a Boolean parameter")
    with contextlib.redirect_stdout(io.StringIO()):
        climb = simulate_fmu(fmu, start_time=0, stop_time=6.0, step_size=STEP,
                             output_interval=STEP, output=["unit0_x_m", "unit0_vx_m_s"],
                             start_values={"initial_speed_m_s": U, "grade_pct": 4.0})
    err = float(np.max(np.abs(climb["unit0_x_m"] - np.interp(
        climb["time"], graded["t_s"], graded["unit0_x_m"]))))
    report.append(f"FMI {version}: grade_pct = 4: unit0_x_m largest difference from "
                  f"simulate --grade 4 {err:.3e} (tolerance 1e-3)")
    if not err < 1e-3:
        failures.append(f"FMI {version}: on the grade unit0_x_m differs by {err}")

    # Backing on the reverse-speed input.
    slow = 5 / 3.6
    with contextlib.redirect_stdout(io.StringIO()):
        back = simulate_fmu(fmu, start_time=0, stop_time=30.0, step_size=0.05,
                            output_interval=0.05, output=["unit0_x_m", "unit0_vx_m_s"],
                            start_values={"initial_speed_m_s": slow, "reverse_speed_m_s": slow})
    vx, x = float(back["unit0_vx_m_s"][-1]), back["unit0_x_m"]
    report.append(f"FMI {version}: reverse_speed_m_s = {slow:.3f}: after 30 s unit0_vx_m_s = "
                  f"{vx:.4f} m/s, furthest forward {x.max():.2f} m, at the end {x[-1]:.2f} m")
    if not (abs(vx + slow) < 0.01 and x[-1] < x.max() - 10):
        failures.append(f"FMI {version}: did not back up on reverse_speed_m_s ({vx} m/s)")

finish(report, failures, "fmpy checks passed")
