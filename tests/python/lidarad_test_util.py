"""Shared paths and helpers of the Python tests (run by ctest: PYTHONPATH, LIDARAD_BIN are set)."""

import csv
import os
import subprocess

import numpy as np

SOURCE_DIR = os.environ.get("LIDARAD_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
LIDARAD_BIN = os.environ.get("LIDARAD_BIN", os.path.join(SOURCE_DIR, "build", "apps", "lidarad"))
# a fixed net with SUMO traffic (no netconvert per seed): the roundabout, ~500-step IDM episodes
ROUNDABOUT = os.path.join(SOURCE_DIR, "scenarios", "roundabout_net.yaml")
# a procedural map per seed (MetaDrive's S block after the first): ~95-step IDM episodes
STRAIGHT = os.path.join(SOURCE_DIR, "scenarios", "straight.yaml")


def run_lidarad(*args, timeout=600):
    """Runs the lidarad program; returns its stdout (raises with its output when it fails)."""
    p = subprocess.run([LIDARAD_BIN, *args], capture_output=True, text=True, timeout=timeout)
    if p.returncode != 0:
        raise AssertionError(f"lidarad {' '.join(args)} failed ({p.returncode}):\n{p.stdout}\n{p.stderr}")
    return p.stdout


def read_trace_obs(path):
    """`lidarad eval --trace-obs` rows as [(seed, step, obs float32 [259])]."""
    rows = []
    with open(path, newline="") as f:
        reader = csv.reader(f)
        next(reader)
        for r in reader:
            rows.append((int(r[0]), int(r[1]), np.array(r[2:], dtype=np.float32)))
    return rows
