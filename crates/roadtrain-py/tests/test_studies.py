"""assess, stability, sweep and sample against the CLI's files, and the Dask path against the
local one (run by .ci/run in a venv; ROADTRAIN_BIN names the CLI binary)."""

import json
import os
import pickle
import subprocess

import numpy as np
import pandas as pd
import pytest

import roadtrain

BIN = os.environ.get("ROADTRAIN_BIN", "roadtrain")
EMS = "ems-truck-dolly-semitrailer"
# The lane change with the driver on the prescribed path (no calibration runs): the cheap case
# of the sweep benchmark.
FAST = {"calibrate": 0}


def cli(*args, cwd=None):
    return subprocess.run([BIN, *args], check=True, capture_output=True, text=True, cwd=cwd)


def read_sweep_csv(path):
    """The CLI's sweep.csv as sweep() returns it: floats read back exactly, text kept as is."""
    df = pd.read_csv(path, engine="python", keep_default_na=False,
                     na_values={c: [""] for c in pd.read_csv(path, nrows=0).columns
                                if c not in ("status", "stops")})
    for c in ("status", "stops"):
        df[c] = df[c].astype(object)
    return df


@pytest.fixture(scope="module")
def ems():
    return roadtrain.Vehicle.preset(EMS)


@pytest.fixture(scope="module")
def assessed(ems):
    return roadtrain.assess(ems)


def test_assess_summary_equals_the_clis_and_write_gives_its_files(tmp_path, ems, assessed):
    cli("assess", "--out", str(tmp_path / "cli"))
    with open(tmp_path / "cli" / "summary.json") as f:
        theirs = json.load(f)
    ours = assessed.summary
    # Everything but the time of the run is the same, numbers bit for bit.
    for d in (ours, theirs):
        d.pop("date")
    assert ours == theirs
    assert ours["measures"]["lssp"]["value"] == theirs["measures"]["lssp"]["value"]
    m = assessed.measures
    assert m.loc["lssp", "value"] == theirs["measures"]["lssp"]["value"]
    assert m.loc["lssp", "unit"] == "m" and bool(m.loc["lssp", "pass"]) is True
    assert assessed.complete
    assert m.index[0] == "lssp" and len(m) == len(theirs["measures"])
    assessed.write(tmp_path / "py")
    assert sorted(os.listdir(tmp_path / "py")) == sorted(os.listdir(tmp_path / "cli"))
    for name in ["pbs-low-speed-turn.csv", "eigenvalues.csv", "frequency-response.csv"]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    report = (tmp_path / "py" / "report.html").read_text()
    assert "<svg" in report and ems.name in report
    # The runs are the time histories of the files.
    run = assessed.runs["pbs-lane-change"]
    theirs_run = pd.read_csv(tmp_path / "cli" / "pbs-lane-change.csv", engine="python")
    assert np.array_equal(run["phi2_rad"], theirs_run["phi2_rad"].to_numpy())
    assert "low-speed swept path" in assessed.table


def test_assess_settings_and_errors(ems):
    with pytest.raises(roadtrain.RoadtrainError, match="rule sets are"):
        roadtrain.assess(ems, rules="nope")
    with pytest.raises(ValueError, match="PBS levels are 1, 2, 3 and 4"):
        roadtrain.assess(ems, level=7)
    with pytest.raises(ValueError, match="mu = 9"):
        roadtrain.assess(ems, mu=9.0)


def test_stability_equals_the_clis(tmp_path, ems):
    s = roadtrain.stability(ems, speeds_kmh=[60, 80, 100])
    cli("stability", "--speeds", "60:100:20", "--out", str(tmp_path / "cli"))
    with open(tmp_path / "cli" / "stability.json") as f:
        assert s.summary == json.load(f)
    theirs = pd.read_csv(tmp_path / "cli" / "eigenvalues.csv", engine="python")
    pd.testing.assert_frame_equal(s.eigenvalues, theirs, check_exact=True)
    assert set(s.eigenvalues["speed_kmh"]) == {60, 80, 100}
    # Straight running of the EMS is stable: every eigenvalue in the left half-plane.
    assert (s.eigenvalues["real_1_s"] < 0).all()
    s.write(tmp_path / "py")
    assert (tmp_path / "py" / "eigenvalues.csv").read_bytes() == (tmp_path / "cli" / "eigenvalues.csv").read_bytes()
    with pytest.raises(ValueError, match="speeds_kmh"):
        roadtrain.stability(ems, speeds_kmh=[])


def test_sweep_equals_the_clis_csv(tmp_path, ems):
    values = [6.0, 6.5, 7.0, 7.5]
    df = roadtrain.sweep(ems, {"units.semitrailer.cog_x_m": values}, manoeuvre="pbs-lane-change",
                         settings=FAST)
    cli("sweep", "--manoeuvre", "pbs-lane-change", "--set", "calibrate=0",
        "--vary", "units.semitrailer.cog_x_m=" + ",".join(repr(v) for v in values),
        "--out", str(tmp_path / "cli"))
    theirs = read_sweep_csv(tmp_path / "cli" / "sweep.csv")
    pd.testing.assert_frame_equal(df, theirs, check_exact=True, check_dtype=False)
    assert list(df["case"]) == [0, 1, 2, 3] and (df["status"] == "ok").all()
    # The semitrailer's CoG moving back (towards its axles) changes its peak articulation.
    assert df["peak_phi2_rad"].nunique() == 4


def test_sample_is_reproducible_and_matches_the_cli(tmp_path, ems):
    draws = {"units.semitrailer.cog_height_m": ("uniform", 1.6, 2.4),
             "units.semitrailer.cog_x_m": ("normal", 6.8, 0.2)}
    a = roadtrain.sample(draws, 8, seed=5)
    b = roadtrain.sample(draws, 8, seed=5)
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    assert not a.equals(roadtrain.sample(draws, 8, seed=6))
    # Latin hypercube: one draw of the uniform key in each eighth of its range.
    strata = sorted(((a["units.semitrailer.cog_height_m"] - 1.6) / 0.8 * 8).astype(int))
    assert strata == list(range(8))
    df = roadtrain.sweep(ems, cases=a, manoeuvre="pbs-lane-change", settings=FAST)
    cli("sweep", "--manoeuvre", "pbs-lane-change", "--set", "calibrate=0", "--sample", "8",
        "--seed", "5", "--vary", "units.semitrailer.cog_height_m=uniform:1.6:2.4",
        "--vary", "units.semitrailer.cog_x_m=normal:6.8:0.2", "--out", str(tmp_path / "cli"))
    theirs = read_sweep_csv(tmp_path / "cli" / "sweep.csv")
    pd.testing.assert_frame_equal(df, theirs, check_exact=True, check_dtype=False)
    stats = pd.read_csv(tmp_path / "cli" / "statistics.csv")
    assert stats.set_index("measure").loc["srt_g", "cases"] == 8
    with pytest.raises(ValueError, match="must be below HIGH"):
        roadtrain.sample({"k": ("uniform", 2.0, 1.0)}, 4)
    # A design whose tail leaves the key's range is refused before any case runs.
    low = roadtrain.sample({"units.semitrailer.cog_height_m": ("normal", 1.0, 0.5)}, 50)
    with pytest.raises(ValueError, match="smallest value .* must not be negative"):
        roadtrain.sweep(ems, cases=low, manoeuvre="pbs-lane-change", settings=FAST)


def test_sweep_errors_and_failed_cases(ems):
    with pytest.raises(ValueError, match="nearest valid keys"):
        roadtrain.sweep(ems, {"units.semitrailer.cog_z_m": [1.0]}, manoeuvre="pbs-lane-change")
    with pytest.raises(ValueError, match="manoeuvre= or assess=True"):
        roadtrain.sweep(ems, {"units.semitrailer.cog_x_m": [6.0]})
    # A case the vehicle file rejects keeps its row, with the reason as its status.
    df = roadtrain.sweep(ems, {"units.semitrailer.mass_kg": [-1.0, 30000.0]},
                         manoeuvre="pbs-lane-change", settings=FAST)
    assert df["status"][0].startswith("error: case 0") and df["status"][1] == "ok"
    assert np.isnan(df["srt_g"][0]) and df["srt_g"][1] > 0


def test_vehicles_pickle(ems):
    again = pickle.loads(pickle.dumps(ems))
    assert again.to_toml() == ems.to_toml() and again.name == ems.name


def test_a_dask_cluster_gives_the_local_sweep_bit_for_bit(ems):
    distributed = pytest.importorskip("distributed")
    values = list(6.0 + 1.5 * np.arange(200) / 199)
    kw = dict(manoeuvre="pbs-lane-change", settings=FAST)
    local = roadtrain.sweep(ems, {"units.semitrailer.cog_x_m": values}, **kw)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        for batch_size in (None, 7):
            remote = roadtrain.sweep(ems, {"units.semitrailer.cog_x_m": values}, client=client,
                                     batch_size=batch_size, **kw)
            pd.testing.assert_frame_equal(local, remote, check_exact=True)
    assert len(local) == 200 and (local["status"] == "ok").all()


def test_speed_is_a_sweep_key(tmp_path, ems):
    df = roadtrain.sweep(ems, {"manoeuvre.speed_kmh": [70.0, 90.0]}, manoeuvre="pbs-lane-change",
                         settings=FAST)
    cli("sweep", "--manoeuvre", "pbs-lane-change", "--set", "calibrate=0",
        "--vary", "manoeuvre.speed_kmh=70.0,90.0", "--out", str(tmp_path / "cli"))
    pd.testing.assert_frame_equal(df, read_sweep_csv(tmp_path / "cli" / "sweep.csv"),
                                  check_exact=True, check_dtype=False)
    assert df["peak_phi2_rad"][0] != df["peak_phi2_rad"][1]
    with pytest.raises(ValueError, match="has no parameter"):
        roadtrain.sweep(ems, {"manoeuvre.sped_kmh": [70.0]}, manoeuvre="pbs-lane-change")
