#!/usr/bin/env bash
# Alternate grainrig and LIGGGHTS on the same 200-sphere scene (shaking phase: 60 000 steps
# of 1e-5 s), N rounds (default 5), one process at a time, and print each code's median
# wall time, particle-steps/s and the ratio. Needs `liggghts` (Debian package `liggghts`)
# on PATH and a release build of grainrig (cargo build --release).
# Usage: benches/liggghts/compare.sh [ROUNDS]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
rounds="${1:-5}"
command -v liggghts >/dev/null || { echo "liggghts not installed (apt-get install liggghts)" >&2; exit 1; }
bin="$root/target/release/grainrig"
[ -x "$bin" ] || { echo "build grainrig first: cargo build --release" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cp "$here/in.damper200" "$work/"
# The settled bed grainrig shakes, as a LIGGGHTS data file; the open box as an STL mesh.
# the open-box bed (the lid scene ships its own, with spec.lid_height_m set)
bed="$(python3 -c 'import glob, json, sys
for f in sorted(glob.glob(sys.argv[1] + "/rigs/beds/bed-200-*.json")):
    if json.load(open(f))["spec"].get("lid_height_m") is None:
        print(f); break' "$root")"
[ -n "$bed" ] || { echo "compare.sh: no open-box 200-sphere bed under rigs/beds"; exit 1; }
python3 - "$bed" "$work" <<'PY'
import json, sys
bed = json.load(open(sys.argv[1])); out = sys.argv[2]
spec = bed["spec"]; r = spec["radius_m"]; m = spec["mass_kg"]
rho = m / (4.0 / 3.0 * 3.141592653589793 * r ** 3)
lx, ly, _ = spec["inner_size_m"]; h = 0.15
with open(out + "/bed.data", "w") as f:
    f.write("grainrig settled bed %s\n\n%d atoms\n2 atom types\n\n" % (sys.argv[1], len(bed["positions"])))
    f.write("-0.01 %g xlo xhi\n-0.01 %g ylo yhi\n-0.01 %g zlo zhi\n\nAtoms\n\n" % (lx + 0.01, ly + 0.01, h + 0.01))
    for k, p in enumerate(bed["positions"]):
        f.write("%d 1 %.10g %.10g %.12g %.12g %.12g\n" % (k + 1, 2 * r, rho, p[0], p[1], p[2]))
def quad(f, a, b, c, d):
    for t in ((a, b, c), (a, c, d)):
        f.write(" facet normal 0 0 0\n  outer loop\n")
        for v in t:
            f.write("   vertex %g %g %g\n" % v)
        f.write("  endloop\n endfacet\n")
with open(out + "/box.stl", "w") as f:
    f.write("solid box\n")
    quad(f, (0, 0, 0), (lx, 0, 0), (lx, ly, 0), (0, ly, 0))
    quad(f, (0, 0, 0), (0, ly, 0), (0, ly, h), (0, 0, h))
    quad(f, (lx, 0, 0), (lx, 0, h), (lx, ly, h), (lx, ly, 0))
    quad(f, (0, 0, 0), (0, 0, h), (lx, 0, h), (lx, 0, 0))
    quad(f, (0, ly, 0), (lx, ly, 0), (lx, ly, h), (0, ly, h))
    f.write("endsolid box\n")
PY
g=(); l=()
for i in $(seq 1 "$rounds"); do
  # grainrig: one repeat on one thread, through the scene as `grainrig run` shakes it
  gs=$(cd "$root" && "$bin" bench --threads 1 --repeats 1 2>/dev/null | awk -F'|' '/^\| container/ {split($7, a, " "); print a[1]}')
  # LIGGGHTS: the second run's loop time (the shaking phase)
  (cd "$work" && liggghts -in in.damper200 -screen screen.txt -log log.liggghts >/dev/null 2>&1) || { echo "liggghts failed; see $work/screen.txt" >&2; cat "$work/screen.txt" >&2 || true; exit 1; }
  ls=$(grep "Loop time of" "$work/log.liggghts" | tail -n1 | awk '{print $4}')
  echo "round $i: grainrig ${gs} s, LIGGGHTS ${ls} s"
  g+=("$gs"); l+=("$ls")
done
python3 - "${g[*]}" "${l[*]}" <<'PY'
import sys, statistics as st
g = [float(x) for x in sys.argv[1].split()]; l = [float(x) for x in sys.argv[2].split()]
ps = 200 * 60000
print("| code | wall s median (min-max) | particle-steps/s |")
print("|---|---|---|")
for name, v in (("grainrig (1 thread)", g), ("LIGGGHTS 3.8 (1 process)", l)):
    print("| %s | %.3f (%.3f-%.3f) | %.3e |" % (name, st.median(v), min(v), max(v), ps / st.median(v)))
print("ratio LIGGGHTS/grainrig wall time: %.2f" % (st.median(l) / st.median(g)))
PY
