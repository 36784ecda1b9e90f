"""Writes the JSON Schemas (draft 2020-12) of the commands not covered by
make_run_schemas.py and make_analyse_schemas.py: `material master|fit|query|kv`, `sweep`,
`merge`, `stability` and `precision` with `--json`.

Unlike those two (written from the result types' field lists), these are *inferred* with
genson (PyPI) from each command's output on the bundled fixtures, then tightened: every
object closed (`additionalProperties: false`), a key that is present on every run required,
integers kept as integers. They are a snapshot of the output's shape, reviewed by hand when
regenerated; `tests/hostile_run.rs` checks the same commands' output against them, so a key
that changes type (a count turning into a float), disappears, turns null or is added without
the schema being regenerated fails a test.

Run from the repository root after `cargo build --release`:
    pip install genson && python3 schemas/make_other_schemas.py
"""
import json
import subprocess
import sys
import tempfile
from pathlib import Path

from genson import SchemaBuilder

EXE = "target/release/grainrig"
D = "fixtures/material/dmta_blue_elastomer.csv"


def out(*args):
    r = subprocess.run([EXE, *args, "--json"], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{args}: {r.stderr}")
    return json.loads(r.stdout)


def close(s):
    """Close every object and keep genson's required lists (keys seen on every sample)."""
    if isinstance(s, dict):
        if s.get("type") == "object" or "properties" in s:
            s["additionalProperties"] = False if "properties" in s else s.get("additionalProperties", True)
        for v in list(s.values()):
            close(v)
    elif isinstance(s, list):
        for v in s:
            close(v)
    return s


def schema(title, samples):
    b = SchemaBuilder(schema_uri="https://json-schema.org/draft/2020-12/schema")
    for x in samples:
        b.add_object(x)
    s = close(b.to_schema())
    s["title"] = title
    s["description"] = ("Inferred by schemas/make_other_schemas.py (genson) from the output "
                        "on the bundled fixtures; closed objects; checked in tests/hostile_run.rs.")
    return s


def main():
    tmp = Path(tempfile.mkdtemp())
    model = str(tmp / "blue.toml")
    cmds = {
        "material-master": [
            out("material", "master", "--data", D),
            out("material", "master", "--data", D, "--reference-c", "15", "--shift", "given-wlf"),
            out("material", "master", "--data", "fixtures/material/dmta_blue_elastomer_trios.txt"),
        ],
        "material-fit": [
            out("material", "fit", "--data", D, "--terms", "20", "--compare",
                "fixtures/material/prony_table_3_1_20c.csv@20", "--out", model),
        ],
        "material-query": [
            out("material", "query", "--model", model, "--temperature-c", "10", "--frequency-hz", "200"),
        ],
        "material-kv": [
            out("material", "kv", "--model", model, "--temperature-c", "20", "--frequency-hz", "100",
                "--band-hz", "10,1000"),
        ],
        "sweep": [
            out("sweep", "rigs/studies/ishigami-sobol.toml", "--out-dir", str(tmp / "sobol")),
            out("sweep", "analytic:damper", "--vary", "acceleration_amplitude_g=0.5:6:4",
                "--out-dir", str(tmp / "damper")),
            # a study with [[thesis]] checks and a labelled axis (its points reused from out/
            # when present: 18 DEM points, about 30 s otherwise)
            out("sweep", "rigs/studies/contact-laws-power-vs-frequency.toml"),
        ],
        "stability": [out("stability", "--only", "drop")],
        "precision": [
            out("precision", "analytic:power-trace", "--vary", "record_cycles=5,10,20",
                "--reference", "record_cycles=200", "--output", "power_w",
                "--plot-dir", str(tmp / "prec")),
        ],
    }
    for k in (1, 2):
        cmds["sweep"].append(out("sweep", "rigs/studies/ishigami-sobol.toml", "--shard", f"{k}/2",
                                 "--out-dir", str(tmp / f"s{k}")))
    parts = sorted(str(p) for p in tmp.glob("s[12]/*.shard-*-of-2.json"))
    cmds["merge"] = [out("merge", *parts, "--out-dir", str(tmp / "merged"))]
    for name, samples in cmds.items():
        path = Path("schemas") / f"{name}.schema.json"
        path.write_text(json.dumps(schema(f"grainrig {name.replace('-', ' ')} --json", samples),
                                   indent=2, ensure_ascii=False) + "\n")
        print("wrote", path)


if __name__ == "__main__":
    main()
