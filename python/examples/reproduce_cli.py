"""grainrig from Python, beside the command line: the main job and a fixture trace.

Run from the repository root after `pip install ./python`:
    python python/examples/reproduce_cli.py
It prints the Python module's numbers and, when a CLI binary is found ($GRAINRIG, else
target/release/grainrig as the README's `cargo run --release` builds it, target/debug/grainrig,
or `grainrig` on the PATH), the CLI's for the same inputs: they are the same library calls, so
they agree to the last bit.
"""
import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np

import grainrig

exe = os.environ.get("GRAINRIG") or next(
    (p for p in ("target/release/grainrig", "target/debug/grainrig") if Path(p).exists()),
    shutil.which("grainrig"))


def cli(*args):
    if not exe or not Path(exe).exists():
        print("  (no grainrig binary found: build it with `cargo build --release` to compare)")
        return None
    return json.loads(subprocess.run([exe, *args, "--json"], check=True,
                                     capture_output=True, text=True).stdout)


# 1. The main job: the shaken container, 50 Hz, 1.6 g, 200 spheres (Table 7.1).
r = grainrig.run("rigs/container-vertical-50hz.toml")
p = r["points"][0]
print(f"main job   steady P = {p['headline_power_w']:.6g} ± {p['headline_power_w_uncertainty']:.2g} W, "
      f"DEM energy slope {p['power_w']:.6g} ± {p['power_w_uncertainty']:.2g} W, "
      f"rig power flow {p['rig_power_w']:.6g} W, Γ = {p['gamma']:.4g}")
ref = cli("run", "rigs/container-vertical-50hz.toml")
if ref:
    q = ref["points"][0]
    keys = ("headline_power_w", "power_w", "rig_power_w")
    print(f"  CLI      steady P = {q['headline_power_w']:.6g} W, slope {q['power_w']:.6g} W, "
          f"rig {q['rig_power_w']:.6g} W:",
          "same" if all(q[k] == p[k] for k in keys) else "DIFFERENT")

# 2. A fixture trace: mass–spring–dashpot at 44 Hz, analysed from numpy arrays.
d = np.genfromtxt("fixtures/signal/msd_44hz.csv", delimiter=",", names=True)
r = grainrig.power(d["time_s"], d["force_n"], d["accel_m_s2"])
print(f"msd_44hz   P = {r['power_w']:.9g} ± {r['power_w_uncertainty']:.2g} W, "
      f"C_eq = {r['ceq_n_s_per_m']:.6g} N s/m at {r['frequency_hz']:.6g} Hz")
ref = cli("analyse", "power", "fixtures/signal/msd_44hz.csv")
if ref:
    print(f"  CLI      P = {ref['power_w']:.9g} W:", "same" if ref["power_w"] == r["power_w"] else "DIFFERENT")
