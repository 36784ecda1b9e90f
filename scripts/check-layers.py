#!/usr/bin/env python3
"""Check the crate's module layering: every `crate::<module>` reference in code (doc comments
and comments ignored) must point to the same module or a lower layer, and the graph of
modules must have no cycle (also checked between the files of different modules, with
`super::` paths resolved; cycles among the files of one module are listed, not refused).
Prints the dependency table; exit 1 on a violation.

Layers, top to bottom (a module may use only modules of a lower layer):
  scene            scene files, kind dispatch, materials, composed experiments
  rig, study       virtual instruments; sweeps and sensitivity studies
  dem, lowamp      the DEM engine; the equivalent-solid model
  contact          contact laws
  material, signal viscoelastic materials; trace I/O and analysers
  plot, report,    figures; tables and JSON;
  table            the small CSV table reader
  io, units        safe files and fingerprints; g, Γ, C_eq
  error            typed errors
Usage: python3 scripts/check-layers.py [src]
"""
import os, re, sys
LAYER = {"scene": 7, "rig": 6, "study": 6, "dem": 5, "lowamp": 5, "contact": 4,
         "material": 3, "signal": 3, "plot": 2, "report": 2, "table": 2, "io": 1, "progress": 1,
         "units": 1, "error": 0}
root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "src")
ref = re.compile(r"\bcrate::([a-z_]+)")
ref2 = re.compile(r"\bcrate::([a-z_]+)::([a-z_]+)")
sub_edges = {}
use_group = re.compile(r"use\s+crate::\{([^}]*)\}", re.S)
edges, bad = {}, []
for dirpath, _, files in os.walk(root):
    for f in files:
        if not f.endswith(".rs"):
            continue
        path = os.path.join(dirpath, f)
        rel = os.path.relpath(path, root)
        top = rel.split(os.sep)[0].removesuffix(".rs")
        if top in ("lib", "main", "cli"):
            continue
        if top not in LAYER:
            bad.append(f"{rel}: module '{top}' has no layer in scripts/check-layers.py")
            continue
        code = []
        for line in open(path, encoding="utf-8"):
            s = line.split("//", 1)[0]
            code.append(s)
        text = "".join(code)
        targets = set(ref.findall(text))
        for g in use_group.findall(text):
            targets |= {t.strip().split("::")[0] for t in g.split(",") if t.strip()}
        parts = rel.removesuffix(".rs").split(os.sep)
        me2 = "::".join(parts[:2]) if len(parts) > 1 and parts[1] != "mod" else top
        # `super::x` paths, resolved against the file's module path, count like `crate::` ones.
        modpath = [x for x in parts if x != "mod"]
        pairs = set(ref2.findall(text))
        for ups, name in re.findall(r"\b((?:super::)+)([a-z_]+)", text):
            base = modpath[: len(modpath) - ups.count("super::")]
            full = base + [name]
            if len(full) >= 2:
                pairs.add((full[0], full[1]))
        for a, b in pairs:
            other = f"{a}::{b}"
            if os.path.isdir(os.path.join(root, a)) and (os.path.exists(os.path.join(root, a, b + ".rs")) or os.path.isdir(os.path.join(root, a, b))):
                if other != me2 and me2 != top:
                    sub_edges.setdefault(me2, set()).add(other)
        for t in targets:
            if t in ("Error", "Result", "InputError"):
                t = "error"
            if t == top or t not in LAYER:
                continue
            edges.setdefault(top, {}).setdefault(t, set()).add(rel)
            if LAYER[t] >= LAYER[top]:
                bad.append(f"{rel}: {top} (layer {LAYER[top]}) uses {t} (layer {LAYER[t]})")
# cycles among top-level modules (Tarjan-free: DFS with colours)
colour, stack, cycles = {}, [], []
def dfs(u):
    colour[u] = 1; stack.append(u)
    for v in edges.get(u, {}):
        if colour.get(v) == 1:
            cycles.append(stack[stack.index(v):] + [v])
        elif colour.get(v) is None:
            dfs(v)
    stack.pop(); colour[u] = 2
for m in sorted(LAYER):
    if colour.get(m) is None:
        dfs(m)
colour, stack = {}, []
def dfs2(u):
    colour[u] = 1; stack.append(u)
    for v in sorted(sub_edges.get(u, ())):
        if colour.get(v) == 1:
            cycles.append(stack[stack.index(v):] + [v])
        elif colour.get(v) is None:
            dfs2(v)
    stack.pop(); colour[u] = 2
top_cycles = len(cycles)
for m in sorted(sub_edges):
    if colour.get(m) is None:
        dfs2(m)
# Cycles among the files of one module (a type and its readers calling each other) are
# reported, not refused; a cycle that crosses modules is also a top-level cycle and fails.
inner = [c for c in cycles[top_cycles:] if len({x.split("::")[0] for x in c}) == 1]
cycles = cycles[:top_cycles] + [c for c in cycles[top_cycles:] if c not in inner]
for m in sorted(edges, key=lambda m: -LAYER[m]):
    print(f"{m:9s} -> {', '.join(sorted(edges[m], key=lambda t: -LAYER[t]))}")
for c in cycles:
    bad.append("cycle: " + " -> ".join(c))
if inner:
    print("\nwithin-module file cycles (allowed):")
    for c in inner:
        print("  " + " -> ".join(c))
if bad:
    print("\nlayering violations:")
    for b in sorted(set(bad)):
        print("  " + b)
    sys.exit(1)
print(f"\nno cycles ({len(edges)} modules, {sum(len(v) for v in sub_edges.values())} submodule edges checked); every module uses only lower layers")
