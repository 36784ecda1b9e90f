#!/usr/bin/env bash
# The Python module (python/, maturin + PyO3): a venv with maturin, numpy, pytest and meshio
# from PyPI, the module built and installed into it, then its tests (python/tests). Called
# from .ci/run; runs as well by hand from a fresh clone (`bash .ci/python.sh`).
#
# Quick: the module is built with the main crate's dev profile into the main target
# directory (CARGO_TARGET_DIR), so the dependencies compiled for the test suite are reused;
# the tests compare with target/debug/grainrig's JSON, built here if missing.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
venv=${GRAINRIG_VENV:-$root/target/python-venv}
python=${PYTHON:-python3}

"$python" -c 'import sys; assert sys.version_info >= (3, 9), sys.version' \
  || { echo "python.sh: Python ≥ 3.9 is needed"; exit 1; }
if [ ! -x "$venv/bin/python" ]; then
  "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
  "maturin>=1.5,<2" "numpy>=1.21" "pytest>=7" "meshio>=5"

export CARGO_TARGET_DIR=$root/target
# In CI, .ci/run's `cargo nextest run --no-run` has just built target/debug/grainrig; by
# hand, build it (it may be stale).
if [ -z "${CI:-}" ] || [ ! -x target/debug/grainrig ]; then
  cargo build --bin grainrig
fi
# Build the wheel (dev profile, shared target directory) and install it into the venv.
rm -rf "$root/target/wheels"
(cd python && VIRTUAL_ENV=$venv "$venv/bin/maturin" build --profile dev --interpreter "$venv/bin/python" \
  --out "$root/target/wheels" --quiet)
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps \
  "$root"/target/wheels/grainrig-*.whl

# From the repository root, so `import grainrig` is the installed module, not python/grainrig.
cd "$root"
GRAINRIG="$root/target/debug/grainrig" GRAINRIG_ROOT="$root" \
  "$venv/bin/python" -m pytest -q --import-mode=importlib -p no:cacheprovider python/tests
