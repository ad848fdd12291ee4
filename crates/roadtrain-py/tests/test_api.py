"""The Python API against the CLI and the physics it wraps (run by .ci/run in a venv).

ROADTRAIN_BIN names the CLI binary the results are compared with.
"""

import csv
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import roadtrain

BIN = os.environ.get("ROADTRAIN_BIN", "roadtrain")
EMS = "ems-truck-dolly-semitrailer"
LANE_CHANGE = "single-sine:amp=1.5deg,freq=0.4Hz,start=1s"


def cli_csv(tmp_path, *args):
    out = tmp_path / "run.csv"
    subprocess.run([BIN, "simulate", *args, "--out", str(out)], check=True, capture_output=True)
    with open(out) as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array([[float(v) for v in r] for r in rows[1:]])
    return {h: values[:, k] for k, h in enumerate(header)}


def test_presets_and_vehicles(tmp_path):
    names = roadtrain.presets()
    assert EMS in names and "tractor-semitrailer" in names
    ems = roadtrain.Vehicle.preset(EMS)
    assert ems.units == ["truck", "dolly", "semitrailer"]
    again = roadtrain.Vehicle.from_toml(ems.to_toml())
    assert again.name == ems.name
    path = tmp_path / "v.toml"
    path.write_text(ems.to_toml())
    assert roadtrain.Vehicle.load(str(path)).name == ems.name
    heavier = ems.with_values({"units.semitrailer.mass_kg": 40000.0})
    assert "mass_kg = 40000" in heavier.to_toml()


def test_simulate_equals_the_cli_bit_for_bit(tmp_path):
    ems = roadtrain.Vehicle.preset(EMS)
    run = roadtrain.simulate(ems, steer=LANE_CHANGE, speed_kmh=80, duration_s=6)
    cli = cli_csv(tmp_path, "--steer", LANE_CHANGE, "--speed", "80", "--duration", "6")
    assert run.columns == list(cli)
    for name in ["phi1_rad", "phi2_rad", "unit2_y_m", "wheel_truck_a1_l_fy_n"]:
        assert np.array_equal(run[name], cli[name]), name
    assert run.completed and run.stop_reason == "reached the end time"
    assert run.units["unit2_ay_m_s2"] == "m/s²"
    frame = pytest.importorskip("pandas")
    df = run.to_pandas()
    assert list(df.columns) == run.columns and len(df) == len(run)


def test_steer_arrays_brakes_manoeuvres_and_channels(tmp_path):
    ems = roadtrain.Vehicle.preset(EMS)
    t = np.linspace(0, 5, 51)
    a = np.radians(1.0) * np.sin(2 * np.pi * 0.5 * t)
    run = roadtrain.simulate(ems, steer=(t, a), speed_kmh=60, duration_s=5)
    # The table's row at 0.5 s is the sample at 0.5 s (read 1 ns before its breakpoint, as
    # every input at a breakpoint is).
    assert run["steer_rad"][50] == pytest.approx(a[5], abs=1e-10)
    braked = roadtrain.simulate(ems, speed_kmh=80, duration_s=3, brake="all:0.3g@1s")
    assert braked["unit0_vx_m_s"][-1] < 80 / 3.6 - 3
    turn = roadtrain.simulate(ems, manoeuvre="pbs-low-speed-turn")
    cli = cli_csv(tmp_path, "--manoeuvre", "pbs-low-speed-turn")
    assert np.array_equal(turn["unit2_x_m"], cli["unit2_x_m"])
    # A channel held from the start: ice under the truck's left wheels while braking.
    split = roadtrain.simulate(
        ems, speed_kmh=80, duration_s=2,
        inputs={"speed_controller_on": 0, "wheel_truck_a1_l_brake_torque_n_m": 8000.0})
    assert split["unit0_y_m"][-1] > 0
    assert split.events == [] or all("time_s" in e for e in split.events)


def test_abs_grades_and_the_powertrain_through_the_manoeuvres(tmp_path):
    ems = roadtrain.Vehicle.preset(EMS)
    # ABS: a manoeuvre parameter; the run says so and no wheel locks, as in the CLI.
    stop = roadtrain.simulate(ems, manoeuvre="straight-braking", settings={"abs": 1, "decel_g": 1})
    cli = cli_csv(tmp_path, "--manoeuvre", "straight-braking", "--set", "abs=1", "--set", "decel_g=1")
    assert np.array_equal(stop["unit0_x_m"], cli["unit0_x_m"])
    what = [e["what"] for e in stop.events]
    assert what[0].startswith("brakes with ABS")
    # No wheel locks while ABS regulates: only below its 15 km/h cut-out (UN R13 lets them).
    for e in stop.events:
        if e["what"].startswith("wheel lock"):
            k = int(np.searchsorted(stop["t_s"], e["time_s"]))
            assert stop["unit0_vx_m_s"][min(k, len(stop["t_s"]) - 1)] < 15 / 3.6, e
    # The powertrain's runs: the acceleration from rest shifts up through the gears.
    run = roadtrain.simulate(ems, manoeuvre="acceleration", settings={"duration_s": 10})
    assert run["gear"][-1] > run["gear"][0] and run["engine_speed_rpm"].max() > 1000
    # A climb: the startability run on 16 % does not climb 10 m (the EMS starts on 14.65 %).
    climb = roadtrain.simulate(ems, manoeuvre="startability", settings={"grade_pct": 16})
    assert climb["unit0_x_m"][-1] < 10
    # The open-loop run takes the CLI's switches: a grade through the engine, braking with ABS.
    up = roadtrain.simulate(ems, speed_kmh=30, duration_s=5, grade="6", powertrain=True)
    cli = cli_csv(tmp_path, "--speed", "30", "--duration", "5", "--grade", "6", "--powertrain")
    assert np.array_equal(up["unit0_x_m"], cli["unit0_x_m"]) and "gear" in up.columns
    braked = roadtrain.simulate(ems, speed_kmh=80, duration_s=4, brake="all:1g@1s/0.3s", abs=True)
    cli = cli_csv(tmp_path, "--speed", "80", "--duration", "4", "--brake", "all:1g@1s/0.3s", "--abs")
    assert np.array_equal(braked["unit0_x_m"], cli["unit0_x_m"])
    assert braked.events[0]["what"].startswith("brakes with ABS")
    with pytest.raises(roadtrain.RoadtrainError, match="no `powertrain` table"):
        roadtrain.simulate(roadtrain.Vehicle.preset("ghandriz-a-double"), speed_kmh=30,
                           duration_s=1, powertrain=True)


def test_the_dynamic_roll_model_in_runs_and_the_simulator(tmp_path):
    ems = roadtrain.Vehicle.preset(EMS)
    run = roadtrain.simulate(ems, steer=LANE_CHANGE, speed_kmh=80, duration_s=6, roll="dynamic")
    cli = cli_csv(tmp_path, "--steer", LANE_CHANGE, "--speed", "80", "--duration", "6",
                  "--roll", "dynamic")
    assert run.columns == list(cli)
    for name in ["roll_group0_ltr", "roll_group1_ltr", "roll_body1_rad", "unit2_y_m"]:
        assert np.array_equal(run[name], cli[name]), name
    assert "roll_body1_rad" not in roadtrain.simulate(
        ems, steer=LANE_CHANGE, speed_kmh=80, duration_s=1).columns
    sim = roadtrain.Simulator(ems, initial_speed_m_s=80 / 3.6, roll="dynamic")
    sim.set_inputs(steer_rad=0.02)
    sim.advance_to(3.0)
    out = sim.outputs()
    assert out["roll_body1_rad"] > 0.005 and out["roll_group1_ltr"] > 0.05, out
    with pytest.raises(roadtrain.RoadtrainError, match="roll models are"):
        roadtrain.simulate(ems, steer=LANE_CHANGE, speed_kmh=80, duration_s=1, roll="stiff")


def test_quasi_static_wheels_in_runs_and_the_simulator(tmp_path):
    ems = roadtrain.Vehicle.preset(EMS)
    run = roadtrain.simulate(ems, steer=LANE_CHANGE, speed_kmh=80, duration_s=6,
                             wheels="quasi-static")
    cli = cli_csv(tmp_path, "--steer", LANE_CHANGE, "--speed", "80", "--duration", "6",
                  "--wheels", "quasi-static")
    for name in ["phi2_rad", "hub_truck_a2_l_omega_rad_s", "wheel_truck_a2_lo_fx_n"]:
        assert np.array_equal(run[name], cli[name]), name
    dynamic = roadtrain.simulate(ems, steer=LANE_CHANGE, speed_kmh=80, duration_s=6)
    assert np.max(np.abs(run["phi2_rad"] - dynamic["phi2_rad"])) < 1e-3
    sim = roadtrain.Simulator(ems, initial_speed_m_s=80 / 3.6, wheels="quasi-static")
    sim.set_inputs(steer_rad=0.02)
    sim.advance_to(2.0)
    assert sim.outputs()["unit0_vx_m_s"] > 20
    with pytest.raises(roadtrain.RoadtrainError, match="ABS"):
        roadtrain.simulate(ems, speed_kmh=80, duration_s=4, brake="all:0.3g@1s/0.3s", abs=True,
                           wheels="quasi-static")
    with pytest.raises(roadtrain.RoadtrainError, match="not a wheel model"):
        roadtrain.simulate(ems, speed_kmh=80, duration_s=1, wheels="rigid")


def test_reversing_backs_into_a_bay_and_through_standstill(tmp_path):
    ems = roadtrain.Vehicle.preset(EMS)
    limits = ems.jackknife_limits()
    assert len(limits) == 2 and 0 < limits[0] < limits[1] <= np.pi / 2
    with pytest.raises(roadtrain.RoadtrainError, match="lock_deg"):
        ems.jackknife_limits(95)
    # The bay, as the CLI runs it: the last axle on its path, every hinge within its limit.
    bay = roadtrain.simulate(ems, manoeuvre="reverse-90-bay")
    cli = cli_csv(tmp_path, "--manoeuvre", "reverse-90-bay")
    assert np.array_equal(bay["driver_lateral_error_m"], cli["driver_lateral_error_m"])
    assert bay.completed and bay["unit0_vx_m_s"].max() < 0
    assert np.abs(bay["driver_lateral_error_m"]).max() < 0.2
    for j, limit in enumerate(limits):
        assert np.abs(bay[f"phi{j + 1}_rad"]).max() < limit
    # Onto a line from 3 m beside it along a planned approach; through standstill and back.
    line = roadtrain.simulate(ems, manoeuvre="reverse-straight",
                              settings={"lateral_offset_m": 3, "articulation_deg": 10})
    assert line.completed and abs(line["driver_lateral_error_m"][-1]) < 0.01
    back = roadtrain.simulate(ems, manoeuvre="stop-and-reverse")
    changes = [e for e in back.events if e["what"].startswith("direction of travel changed")]
    assert back.completed and len(changes) == 1
    assert np.isfinite(back["unit0_vx_m_s"]).all() and back["unit0_vx_m_s"][-1] < 0
    # The stepping simulator turns round when its target does.
    sim = roadtrain.Simulator(ems, initial_speed_m_s=5 / 3.6)
    sim.advance_to(5.0)
    sim.set_inputs(target_speed_m_s=-5 / 3.6)
    sim.advance_to(35.0)
    assert sim.outputs()["unit0_vx_m_s"] == pytest.approx(-5 / 3.6, abs=0.01)


def test_errors_carry_the_clis_messages(tmp_path):
    bad = roadtrain.Vehicle.preset(EMS).to_toml().replace("mass_kg = 25000", "mass_kg = -1", 1)
    with pytest.raises(roadtrain.RoadtrainError, match=r"mine\.toml.*mass"):
        roadtrain.Vehicle.from_toml(bad, "mine.toml")
    assert issubclass(roadtrain.RoadtrainError, ValueError)
    ems = roadtrain.Vehicle.preset(EMS)
    with pytest.raises(roadtrain.RoadtrainError, match="steer"):
        roadtrain.simulate(ems, steer="wobble:3deg", speed_kmh=80, duration_s=1)
    with pytest.raises(roadtrain.RoadtrainError, match="no such channel"):
        roadtrain.simulate(ems, speed_kmh=80, duration_s=1, inputs={"wheel_truck_a9_l_mu_scale": 1})
    with pytest.raises(roadtrain.RoadtrainError, match="unknown field `mass`.*mass_kg"):
        ems.with_values({"units.semitrailer.mass": 1.0})
    with pytest.raises(roadtrain.RoadtrainError, match="no preset"):
        roadtrain.Vehicle.preset("nope")
    # Messages name this API's arguments, not the command line's flags.
    for call, says in [
        (lambda: roadtrain.simulate(ems, speed_kmh=80, duration_s=1, brake="all:2x@1s"),
         "brake `all:2x@1s`"),
        (lambda: roadtrain.simulate(ems, speed_kmh=80, duration_s=1, grade="steep"), "grade: "),
        (lambda: roadtrain.sample({"k": ("uniform", 1.0, 2.0)}, 0), "n = 0: "),
        (lambda: roadtrain.sweep(ems, {"units.semitrailer.mass": [1.0]},
                                 manoeuvre="pbs-lane-change"), "key `units.semitrailer.mass`"),
    ]:
        with pytest.raises(roadtrain.RoadtrainError) as e:
            call()
        assert says in str(e.value) and "--" not in str(e.value), str(e.value)


def test_the_simulator_steps_saves_and_restores():
    ems = roadtrain.Vehicle.preset(EMS)
    sim = roadtrain.Simulator(ems, initial_speed_m_s=80 / 3.6)
    assert "steer_rad" in sim.inputs()
    sim.set_inputs(steer_rad=0.01)
    sim.advance_to(2.0)
    state = sim.get_state()
    first = []
    for k in range(100):
        sim.set_inputs(steer_rad=0.01 - 0.02 * sim.outputs()["phi1_rad"])
        sim.step(0.01)
        first.append(sim.outputs()["phi2_rad"])
    sim.set_state(state)
    assert sim.time == state.time == 2.0
    again = []
    for k in range(100):
        sim.set_inputs(steer_rad=0.01 - 0.02 * sim.outputs()["phi1_rad"])
        sim.step(0.01)
        again.append(sim.outputs()["phi2_rad"])
    assert first == again
    with pytest.raises(roadtrain.RoadtrainError, match="steering lock"):
        sim.set_inputs(steer_rad=1.0)
    # One call advances at most an hour (advance_to(1e308) ran for ever).
    with pytest.raises(roadtrain.RoadtrainError, match="at most 3600 s"):
        sim.advance_to(1e308)
    # Used from another thread: a RoadtrainError, which `except Exception` catches (it was
    # pyo3's PanicException, a BaseException).
    caught = []

    def other():
        try:
            sim.step(0.01)
        except Exception as e:  # noqa: BLE001 - the point of the test
            caught.append(e)

    t = threading.Thread(target=other)
    t.start()
    t.join()
    assert len(caught) == 1 and isinstance(caught[0], roadtrain.RoadtrainError), caught
    assert "another thread" in str(caught[0])
    sim.step(0.01)


def test_a_run_is_bounded_in_samples_before_it_starts():
    ems = roadtrain.Vehicle.preset(EMS)
    with pytest.raises(roadtrain.RoadtrainError, match="at most 1e6"):
        roadtrain.simulate(ems, speed_kmh=80, duration_s=10000, dt=1e-4)


def test_long_calls_release_the_gil():
    """While a simulation runs in a worker thread, this thread keeps running Python code: a
    call that held the GIL would let it run only before and after (a count, not a timing)."""
    ems = roadtrain.Vehicle.preset(EMS)
    started, done = threading.Event(), threading.Event()

    def job():
        started.set()
        roadtrain.simulate(ems, steer=LANE_CHANGE, speed_kmh=80, duration_s=60)
        done.set()

    worker = threading.Thread(target=job)
    worker.start()
    started.wait()
    spins = 0
    while not done.is_set():
        spins += 1
        time.sleep(0)
    worker.join()
    assert spins > 50, f"only {spins} iterations of this thread ran during the simulation"


def test_the_tyre_inspector_realises_the_road_and_matches_the_cli():
    ems = roadtrain.Vehicle.preset(EMS)
    tyres = ems.tyres()
    static = tyres[tyres.load_case == "static"]
    assert len(static) == 8
    assert np.allclose(static.peak_mu_x, 0.8, rtol=0.01)
    assert np.allclose(static.peak_mu_y, 0.8, rtol=0.01)
    snow = ems.tyres(mu=0.35)
    assert np.allclose(snow[snow.load_case == "static"].peak_mu_y, 0.35, rtol=0.01)
    import json
    cli = json.loads(subprocess.run([BIN, "tyre", EMS, "--json"], check=True,
                                    capture_output=True).stdout)
    assert [r["peak_mu_x"] for r in cli] == list(tyres.peak_mu_x)
    with pytest.raises(roadtrain.RoadtrainError, match="mu = 9"):
        ems.tyres(mu=9.0)
    # At 2.4 × its static load (a dolly axle in a locked stop) the load-sensitive tyre slides
    # at a lower friction than at its static load, as the CLI prints it too.
    heavy = ems.tyres(load_factors=[2.4])
    scaled = heavy[heavy.load_case == "scaled"]
    assert len(scaled) == 8 and np.allclose(scaled.load_factor, 2.4)
    assert (scaled.sliding_mu_x.values < static.sliding_mu_x.values).all()
    cli = json.loads(subprocess.run([BIN, "tyre", EMS, "--json", "--load-factor", "2.4"],
                                    check=True, capture_output=True).stdout)
    assert [r["sliding_mu_x"] for r in cli] == list(heavy.sliding_mu_x)
    with pytest.raises(roadtrain.RoadtrainError, match="load_factors"):
        ems.tyres(load_factors=[0.0])


def test_errors_speak_of_the_api_not_of_command_line_flags():
    ems = roadtrain.Vehicle.preset(EMS)
    for kwargs, name in [(dict(brake="all:9g@1s/0.3s"), "brake"), (dict(grade="1e300"), "grade")]:
        with pytest.raises(roadtrain.RoadtrainError) as e:
            roadtrain.simulate(ems, speed_kmh=80, duration_s=1, **kwargs)
        assert name in str(e.value) and "--" not in str(e.value), str(e.value)
        assert len(str(e.value)) < 200, str(e.value)
