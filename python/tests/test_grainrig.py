"""Tests of the grainrig Python module.

Two kinds of reference, each test says which:
- analytic: closed-form signals whose answer is known (a dashpot's ½c(ωX)², a Kelvin–Voigt
  specimen's k and η = cω/k, a linear energy ramp's slope);
- the command line: the same computation through ``grainrig ... --json`` (the binary named
  by $GRAINRIG, default target/debug/grainrig), which must give the same numbers bit for bit
  on the same samples (the module and the CLI call the same library functions).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import grainrig

ROOT = Path(os.environ.get("GRAINRIG_ROOT", Path(__file__).resolve().parents[2]))
EXE = os.environ.get("GRAINRIG", str(ROOT / "target" / "debug" / "grainrig"))
SIGNAL = ROOT / "fixtures" / "signal"
MATERIAL = ROOT / "fixtures" / "material"


def cli(*args: str) -> dict:
    """`grainrig ARGS --json`, parsed."""
    out = subprocess.run(
        [EXE, *args, "--json"], cwd=ROOT, check=True, capture_output=True, text=True
    ).stdout
    return json.loads(out)


def csv(name: str) -> dict:
    """A fixture trace as columns (numpy's parser: the values the CLI's reader gets)."""
    a = np.genfromtxt(SIGNAL / name, delimiter=",", names=True)
    return {n: np.asarray(a[n], dtype=float) for n in a.dtype.names}


# ---------------------------------------------------------------- power (eq 3-25, 3-35)


def test_power_of_a_dashpot_is_half_c_omega_x_squared():
    # Analytic: F = c·v on x = X sin ωt, whole cycles: P = ½c(ωX)², C_eq = c (eq 3-35).
    fs, f, c, X = 5000.0, 44.0, 12.0, 1e-3
    t = np.arange(int(fs * 0.5)) / fs
    w = 2 * np.pi * f
    v = w * X * np.cos(w * t)
    a = -(w**2) * X * np.sin(w * t)
    r = grainrig.power(t, c * v, a, frequencies_hz=[f])
    assert r["power_w"] == pytest.approx(0.5 * c * (w * X) ** 2, rel=1e-9)
    assert r["ceq_n_s_per_m"] == pytest.approx(c, rel=1e-9)
    assert r["frequency_hz"] == pytest.approx(f, rel=1e-9)
    assert isinstance(r["segment_power_w"], np.ndarray)
    assert r["samples_used"] == 2500 and isinstance(r["samples_used"], int)


def test_power_equals_the_cli_on_a_fixture_trace():
    # CLI reference: `grainrig analyse power fixtures/signal/msd_44hz.csv --json`.
    d = csv("msd_44hz.csv")
    r = grainrig.power(d["time_s"], d["force_n"], d["accel_m_s2"])
    ref = cli("analyse", "power", "fixtures/signal/msd_44hz.csv")
    for k in ("power_w", "power_w_uncertainty", "ceq_n_s_per_m", "frequency_hz", "gamma"):
        assert r[k] == ref[k], k
    assert r["tones"][0]["power_w"] == ref["tones"][0]["power_w"]


def test_power_from_velocity_and_given_frequency():
    # Analytic: the same dashpot with the velocity channel and the tone given.
    fs, f, c, X = 4000.0, 30.0, 5.0, 2e-3
    t = np.arange(4000) / fs
    w = 2 * np.pi * f
    v = w * X * np.cos(w * t)
    r = grainrig.power(t, c * v, v, motion_kind="velocity", frequencies_hz=[f])
    assert r["power_w"] == pytest.approx(0.5 * c * (w * X) ** 2, rel=1e-9)


def test_power_refuses_bad_input_with_a_message():
    t = np.arange(100) / 1000.0
    with pytest.raises(ValueError, match="samples"):
        grainrig.power(t, np.zeros(100), np.zeros(99))
    t2 = t.copy()
    t2[50] += 0.0004
    with pytest.raises(ValueError, match="not uniform"):
        grainrig.power(t2, np.sin(t2), np.sin(t2))
    with pytest.raises(ValueError, match="motion_kind"):
        grainrig.power(t, t, t, motion_kind="jerk")


# ---------------------------------------------------------------- loops (eq 5-18, 3-31)


def test_loop_of_a_kelvin_voigt_specimen():
    # Analytic: F = kx + c·ẋ: stiffness k, η = cω/k (eq 3-31), W = πcωX² per cycle.
    fs, f, k, c, X = 5000.0, 44.0, 29100.0, 37.8, 1e-4
    t = np.arange(int(fs * 0.5)) / fs
    w = 2 * np.pi * f
    x = X * np.sin(w * t)
    F = k * x + c * w * X * np.cos(w * t)
    r = grainrig.loop(t, F, x)
    assert r["stiffness_n_per_m"]["mean"] == pytest.approx(k, rel=1e-3)
    assert r["loss_factor"]["mean"] == pytest.approx(c * w / k, rel=1e-3)
    assert r["energy_per_cycle_j"]["mean"] == pytest.approx(math.pi * c * w * X**2, rel=1e-3)
    assert isinstance(r["cycles"], int) and r["cycles"] >= 20


def test_loop_equals_the_cli_with_rig_constants():
    # CLI reference: the thesis rig's constants on the KV rig fixture.
    d = csv("kv_rig_44hz.csv")
    args = dict(bias_stiffness_n_per_m=19770.0, moving_mass_kg=0.07, particles=3)
    r = grainrig.loop(d["time_s"], d["force_n"], d["disp_m"], accel=d["accel_m_s2"], **args)
    ref = cli(
        "analyse", "loop", "fixtures/signal/kv_rig_44hz.csv",
        "--bias-stiffness-n-per-m", "19770", "--moving-mass-kg", "0.07", "--particles", "3",
    )
    assert r["stiffness_n_per_m"]["mean"] == ref["stiffness_n_per_m"]
    assert r["loss_factor"]["mean"] == ref["loss_factor"]
    assert r["cycles"] == ref["cycles"]


# ---------------------------------------------------------------- energy slopes


def test_energy_of_linear_ramps_after_a_transient():
    # Analytic: E = P·(t − 0.2) after a quiet 0.2 s gives the slope P for each mechanism.
    fs = 1000.0
    t = np.arange(2000) / fs
    ramp = np.clip(t - 0.2, 0.0, None)
    r = grainrig.energy(
        t, {"dissipated_friction_j": 0.3 * ramp, "dissipated_viscous_j": 0.1 * ramp},
        frequency_hz=50.0,
    )
    assert r["total"]["power_w"] == pytest.approx(0.4, rel=1e-9)
    powers = {c["name"]: c["power_w"] for c in r["columns"]}
    assert powers["dissipated_friction_j"] == pytest.approx(0.3, rel=1e-9)
    assert isinstance(r["blocks_used"], int)


def test_energy_equals_the_cli_on_a_fixture_trace():
    # CLI reference: `grainrig analyse energy fixtures/signal/energy_transient.csv --json`.
    d = csv("energy_transient.csv")
    cols = {k: v for k, v in d.items() if k != "time_s"}
    r = grainrig.energy(d["time_s"], cols)
    ref = cli("analyse", "energy", "fixtures/signal/energy_transient.csv")
    assert r["total"]["power_w"] == ref["power_w"]
    assert r["transient_end_s"] == ref["transient_end_s"]


# ---------------------------------------------------------------- material fit and query


@pytest.fixture(scope="module")
def blue_fit():
    return grainrig.fit(MATERIAL / "dmta_blue_elastomer.csv", terms=20)


def test_fit_and_query_equal_the_cli(blue_fit):
    # CLI reference: `grainrig material query --data … --temperature-c 10 --frequency-hz 200`
    # fits the same 20-term series from the same file.
    q = grainrig.query(blue_fit["model"], 10.0, 200.0)
    ref = cli(
        "material", "query", "--data", "fixtures/material/dmta_blue_elastomer.csv",
        "--temperature-c", "10", "--frequency-hz", "200",
    )
    assert q["storage_modulus_pa"] == ref["storage_modulus_pa"]
    assert q["loss_factor"] == ref["loss_factor"]
    assert blue_fit["fit"]["terms"] == 20


def test_query_on_arrays_and_a_saved_model(blue_fit, tmp_path):
    # Reference: the scalar queries of the same model; the model saved as JSON reads back
    # (the layout `grainrig material query --model` reads).
    tc = np.array([0.0, 10.0, 20.0])
    q = grainrig.query(blue_fit["model"], tc, 100.0)
    assert q["storage_modulus_pa"].shape == (3,)
    for i, t in enumerate(tc):
        assert q["loss_factor"][i] == grainrig.query(blue_fit["model"], t, 100.0)["loss_factor"]
    # A softer material when warmer (E' decreases with temperature above the glass transition).
    assert np.all(np.diff(q["storage_modulus_pa"]) < 0)
    p = tmp_path / "blue.json"
    model = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in blue_fit["model"].items()}
    p.write_text(json.dumps(model, default=lambda o: o.tolist()))
    assert grainrig.query(p, 10.0, 100.0)["storage_modulus_pa"] == q["storage_modulus_pa"][1]
    ref = cli("material", "query", "--model", str(p), "--temperature-c", "10", "--frequency-hz", "100")
    assert ref["storage_modulus_pa"] == q["storage_modulus_pa"][1]


# ---------------------------------------------------------------- scenes


def test_run_equals_the_cli_on_a_scene_file():
    # CLI reference: `grainrig run rigs/sdof-loops.toml --json`.
    r = grainrig.run(ROOT / "rigs" / "sdof-loops.toml")
    ref = cli("run", "rigs/sdof-loops.toml")
    assert r["kind"] == "sdof-slider"
    ref.pop("wall_time_s", None)
    for k, v in ref.items():
        if isinstance(v, (int, float)) and k != "run_time_s":
            assert r[k] == v, k


def test_run_of_a_dict_with_overrides_equals_the_file():
    # Reference: the same scene from its file with the same --set.
    import tomllib

    scene = tomllib.loads((ROOT / "rigs" / "sdof-loops.toml").read_text())
    a = grainrig.run(scene, set={"amplitude_m": 2e-3})
    b = grainrig.run(ROOT / "rigs" / "sdof-loops.toml", set={"amplitude_m": 2e-3})
    c = grainrig.run(ROOT / "rigs" / "sdof-loops.toml")
    la, lb, lc = (x["loops"][0]["energy_per_cycle_j"] for x in (a, b, c))
    assert la == lb and la != lc


def test_run_refuses_an_unknown_key_naming_it():
    with pytest.raises(ValueError, match="frequency_hz|no_such_key"):
        grainrig.run(ROOT / "rigs" / "sdof-loops.toml", set={"no_such_key": 1})


# ---------------------------------------------------------------- VTK output (meshio)


def test_vtk_series_reads_in_meshio(tmp_path):
    # References: the CSV snapshot written beside each .vtu (positions, spins), the scene's
    # radius and box size, and the snapshot times k·0.02 s in the .pvd.
    meshio = pytest.importorskip("meshio")
    r = grainrig.run(
        ROOT / "rigs" / "container-vertical-50hz.toml",
        out_dir=tmp_path,
        # 5 cycles: the rig's power analyser needs at least two whole cycles after the
        # transient to give an uncertainty (a NaN would fail the run's result check)
        set={"output.vtk_series": True, "output.snapshots_every_s": 0.02,
             "shaking.duration_s": 0.1, "shaking.transient_s": 0.02},
    )
    pvd = tmp_path / "container-vertical-50hz-snapshots.pvd"
    assert str(pvd) in r["points"][0]["files_written"]
    sets = ET.parse(pvd).getroot().find("Collection").findall("DataSet")
    assert len(sets) == 10
    for k, ds in enumerate(sets[::2]):
        assert float(ds.get("timestep")) == pytest.approx(0.02 * (k + 1), abs=1e-9)
        m = meshio.read(tmp_path / ds.get("file"))
        c = np.genfromtxt(tmp_path / ds.get("file").replace("-particles.vtu", ".csv"),
                          delimiter=",", names=True)
        assert m.points.shape == (200, 3)
        assert np.array_equal(m.points[:, 2], c["z_m"])
        assert np.array_equal(m.point_data["angular_velocity"][:, 0], c["wx_rad_s"])
        assert np.all(m.point_data["radius"] == 0.0151 / 2)
    b = meshio.read(tmp_path / sets[1].get("file"))
    assert b.cells[0].type == "hexahedron"
    assert np.allclose(b.points.max(0) - b.points.min(0), [0.180, 0.120, 0.040], rtol=0, atol=1e-12)


def test_main_job_equals_the_cli():
    # CLI reference: `grainrig run rigs/container-vertical-50hz.toml --json` (the main job).
    r = grainrig.run(ROOT / "rigs" / "container-vertical-50hz.toml")
    ref = cli("run", "rigs/container-vertical-50hz.toml")
    p, q = r["points"][0], ref["points"][0]
    for k in ("power_w", "power_w_uncertainty", "rig_power_w", "friction_power_w", "steps"):
        assert p[k] == q[k], k
