#!/usr/bin/env python3
"""Writes the study's case presets into assets/cases/ (run once; the files are committed).

Design B: central composite on FD, AI, RS (2^3 factorial + 6 axial + centre, alpha = 1.47).
Design C: 3^3 full factorial, FD {2,5,8} %, AI {40,50,60} deg, RS {10,30,50} rpm.
Velocity profiles: AI {50,60} deg x FD {2,5} % x RS {10,15,20} rpm.
Every preset uses the measured DEM parameters (the defaults) and the study's 30 s / last 10 s.

The source of truth for the designs is the C++ planner (`discsim doe plan`, doe/design.cpp); these
presets are examples, and tests/doe/design_test.cpp (PlannerAgreesWithThePresetFiles) keeps them equal."""
import itertools, os

root = os.path.join(os.path.dirname(__file__), "..", "assets", "cases")
LEVELS = {"fd": {-1.47: 0.59, -1: 2.0, 0: 5.0, 1: 8.0, 1.47: 9.41},
          "ai": {-1.47: 35.29, -1: 40.0, 0: 50.0, 1: 60.0, 1.47: 64.71},
          "rs": {-1.47: 5.29, -1: 10.0, 0: 20.0, 1: 30.0, 1.47: 34.71}}

def write(path, title, fd, ai, rs):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(f"# {title}\n# measured DEM parameters (study Table 6), 30 s spinning, responses over the last 10 s\n")
        f.write(f"[run]\nfill_degree_percent = {fd}\ninclination_deg = {ai}\nspeed_rpm = {rs}\n")
        f.write("time_s = 30.0\nwindow_s = 10.0\n")

write(os.path.join(root, "study-centre.toml"), "Study centre point (Design B centre): FD 5 %, AI 50 deg, RS 20 rpm", 5.0, 50.0, 20.0)
runs = [c for c in itertools.product((-1, 1), repeat=3)]
runs += [(a, 0, 0) for a in (-1.47, 1.47)] + [(0, a, 0) for a in (-1.47, 1.47)] + [(0, 0, a) for a in (-1.47, 1.47)]
runs += [(0, 0, 0)]
for k, (x1, x2, x3) in enumerate(runs, 1):
    fd, ai, rs = LEVELS["fd"][x1], LEVELS["ai"][x2], LEVELS["rs"][x3]
    write(os.path.join(root, "design-b", f"run-{k:02d}.toml"),
          f"Design B run {k}: coded ({x1}, {x2}, {x3}) -> FD {fd} %, AI {ai} deg, RS {rs} rpm", fd, ai, rs)
for k, (fd, ai, rs) in enumerate(itertools.product((2.0, 5.0, 8.0), (40.0, 50.0, 60.0), (10.0, 30.0, 50.0)), 1):
    write(os.path.join(root, "design-c", f"run-{k:02d}.toml"), f"Design C run {k}: FD {fd} %, AI {ai} deg, RS {rs} rpm", fd, ai, rs)
for ai, fd, rs in itertools.product((50.0, 60.0), (2.0, 5.0), (10.0, 15.0, 20.0)):
    write(os.path.join(root, "velocity-profile", f"ai{ai:g}-fd{fd:g}-rs{rs:g}.toml"),
          f"Velocity-profile condition: AI {ai} deg, FD {fd} %, RS {rs} rpm (rolling regime)", fd, ai, rs)
