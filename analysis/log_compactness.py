#!/usr/bin/python3
"""Residual-action compactness of logged driving, from one ScenarioNet scenario:

    /usr/bin/python3 -m analysis.log_compactness SCENARIO.pkl [--cell 0.05] [--max-k 5]
                     [--min-length 20] [--min-speed 1.0] [--sdc-only] [--out DIR]

prints the compactness table of analysis/trace_figures.py (K, windows, absolute cells, residual
cells, ratio; the same definition and the same functions) for the commands a car of OUR ego model
would have applied to drive the logged tracks, and with --out writes into DIR
  log_compactness.{png,pdf,svg}   the figure of trace_figures' compactness figure (the cells the
                                  absolute commands and their residuals occupy, the ratio against K)
  log_compactness.json            the table, the scenario id, the tracks used, the constants.

The scenario is read with the project's safe reader (networks/scenarionet_reader.py: plain data
only, a pickle naming anything else is refused before it is loaded).

Tracks: every VEHICLE track and the SDC (metadata.sdc_id); pedestrians and cyclists are left out.
Each contiguous run of valid steps (valid flag set, position, heading and velocity finite) of at
least --min-length steps is one "episode" of the statistic; shorter runs are left out.

Commands, from the logged kinematics at the log's time step dt (metadata.ts: the median step; 0.1 s
when the metadata has no ts). The command a_t is what takes state t to state t+1, so a run of N
steps gives N - 1 commands (forward differences; nothing is smoothed, so the log's own noise stays
in the commands, as it would in a recorded command stream):
  longitudinal  acc_t = (v_{t+1} - v_t) / dt / MAX_ACCEL when >= 0, / MAX_BRAKE when < 0, with
                v = |velocity| the planar speed (our ego, like MetaDrive's with enable_reverse
                off, has no reverse gear: a negative command is a brake, never a reverse throttle)
  steering      steer_t = atan(WHEELBASE * omega_t / v_mid) / MAX_STEER, the kinematic-bicycle
                front-wheel angle, with omega_t = wrap(h_{t+1} - h_t) / dt the yaw rate (the
                heading difference wrapped into [-pi, pi), so a heading crossing +-pi is a small
                turn, not a full one) and v_mid = (v_t + v_{t+1}) / 2. Below --min-speed
                (default 1 m/s) the steering angle is undefined (omega / v of a car at rest is its
                heading noise over ~0) and is set to 0. The speed is the logged box centre's; the
                bicycle model refers it to the rear axle (a factor cos(slip angle) apart: under
                1 % while |steer| < 0.3).
both clipped to [-1, 1] (the JSON counts the clipped ones) and rounded to 1e-9.

Reading it: the SDC's track is the logging car's own localisation, the other tracks are its
perception of other cars. Differenced at 10 Hz, their speeds give accelerations dominated by
step-to-step estimation noise, whose residuals spread wider than the commands themselves (the
JSON gives acc_sd and acc_residual_sd per run), so on all tracks the residual chains need more
cells than the absolute ones; --sdc-only is the ego's driving alone. docs/experiments.md gives the figures measured on the
Waymo scene of ../shared/data.

Errors (a missing or unreadable file, a refused pickle, not a ScenarioNet scenario, no usable
track): one line "analysis.log_compactness: FILE: what" on stderr and exit status 2.
"""
import argparse
import importlib.util
import json
import math
import sys
from pathlib import Path
from typing import Dict, List

import numpy as np

from analysis import trace_figures as tf

SOURCE_DIR = Path(__file__).resolve().parents[1]
READER_PATH = SOURCE_DIR / "networks" / "scenarionet_reader.py"
NAME = "log_compactness"
DEFAULT_DT_S = 0.1  # ScenarioNet logs (Waymo, nuPlan) are 10 Hz; used when metadata has no ts

# ---- our ego model (cosim/ego_vehicle.h, EgoVehicleParams defaults: MetaDrive 0.4.3's
# DefaultVehicle, ../shared/spec/metadrive-task.md section 2) ----
EGO_MASS_KG = 1100.0             # EgoVehicleParams::mass (spec 2: "mass 1100 kg")
EGO_MAX_ENGINE_FORCE_N = 800.0   # EgoVehicleParams::max_engine_force, per wheel, all 4 driven
                                 # (spec 2: sampled in [750, 850] per vehicle; 800 is the default)
EGO_MAX_BRAKE_FORCE = 130.0      # EgoVehicleParams::max_brake_force, Bullet brake value at acc = -1
                                 # (spec 2: sampled in [80, 180]; 130 is the default)
EGO_BRAKE_IMPULSE_DT_S = 0.02    # EgoVehicleParams::brake_impulse_dt
EGO_FRICTION = 0.9               # EgoVehicleParams::friction (spec 2: "Wheel friction 0.9")
EGO_GRAVITY = 9.81               # EgoVehicleParams::gravity
EGO_FRONT_AXLE_M = 1.052         # EgoVehicleParams::front_axle (spec 2: front/rear axle 1.052/1.417 m)
EGO_REAR_AXLE_M = 1.417          # EgoVehicleParams::rear_axle
EGO_MAX_STEERING_DEG = 40.0      # EgoVehicleParams::max_steering_deg (spec 2: max_steering 40 deg;
                                 # core/action.h: steer is a fraction of it)

# The acceleration of |acc| = 1, as our own controller maps an acceleration to a command
# (cosim/idm_mobil_driver.cpp, IdmMobilDriver's longitudinal feed-forward):
#   throttle_scale = 4 max_engine_force / mass = 2.909 m/s^2
#   brake_scale = min(friction g, 4 max_brake_force / brake_impulse_dt / mass) = min(8.829, 23.6)
#               = 8.829 m/s^2 (tyre-limited)
# (That driver also adds the rolling brake's 0.36 m/s^2 to a positive acceleration before it divides;
# the command here is the plain ratio. docs/ego-and-lidar.md "Braking" measures the ODE car's full
# stop at acc = -1 at about 14.2 m/s^2, more than this brake_scale, because its braking tyres take up
# to 2 mu N; the driver's, and this, mapping is the conservative one.)
MAX_ACCEL = 4.0 * EGO_MAX_ENGINE_FORCE_N / EGO_MASS_KG
MAX_BRAKE = min(EGO_FRICTION * EGO_GRAVITY,
                4.0 * EGO_MAX_BRAKE_FORCE / EGO_BRAKE_IMPULSE_DT_S / EGO_MASS_KG)
# cosim/idm_mobil_driver.cpp and cosim/ego_vehicle.cpp: wheelbase = front_axle + rear_axle = 2.469 m
WHEELBASE = EGO_FRONT_AXLE_M + EGO_REAR_AXLE_M
MAX_STEER_RAD = math.radians(EGO_MAX_STEERING_DEG)

CONSTANTS = {
    "max_accel_mps2": MAX_ACCEL,
    "max_brake_mps2": MAX_BRAKE,
    "wheelbase_m": WHEELBASE,
    "max_steering_deg": EGO_MAX_STEERING_DEG,
    "sources": {
        "max_accel_mps2": "4 * max_engine_force 800 N / mass 1100 kg (cosim/ego_vehicle.h "
                          "EgoVehicleParams; throttle_scale of cosim/idm_mobil_driver.cpp)",
        "max_brake_mps2": "min(friction 0.9 * 9.81, 4 * max_brake_force 130 / 0.02 s / 1100 kg) "
                          "(cosim/ego_vehicle.h EgoVehicleParams; brake_scale of "
                          "cosim/idm_mobil_driver.cpp)",
        "wheelbase_m": "front_axle 1.052 + rear_axle 1.417 m (cosim/ego_vehicle.h; spec section 2)",
        "max_steering_deg": "max_steering_deg 40 (cosim/ego_vehicle.h; spec section 2)",
    },
}


class LogError(ValueError):
    """Bad input; the message says what was expected (main prefixes the file)."""


def load_reader():
    """networks/scenarionet_reader.py as a module (networks/ is not a Python package)."""
    spec = importlib.util.spec_from_file_location("scenarionet_reader", READER_PATH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def wrap_angle(a):
    """Angles (rad) into [-pi, pi)."""
    return (np.asarray(a, dtype=np.float64) + math.pi) % (2.0 * math.pi) - math.pi


def derive_commands(heading, velocity, dt: float, min_speed: float) -> Dict[str, np.ndarray]:
    """The commands [-1, 1] that take a car of our ego model from each logged state to the next:
    heading [N] (rad, CCW), velocity [N, 2] (m/s, world frame), dt (s). Returns "acc" and "steer"
    [N - 1] and the unclipped "acc_raw", "steer_raw" (see the module doc)."""
    heading = np.asarray(heading, dtype=np.float64).reshape(-1)
    velocity = np.asarray(velocity, dtype=np.float64)
    speed = np.hypot(velocity[:, 0], velocity[:, 1])
    accel = np.diff(speed) / dt
    acc_raw = np.where(accel >= 0.0, accel / MAX_ACCEL, accel / MAX_BRAKE)
    omega = wrap_angle(np.diff(heading)) / dt
    v_mid = 0.5 * (speed[:-1] + speed[1:])
    moving = v_mid >= min_speed
    delta = np.arctan(WHEELBASE * omega / np.where(moving, v_mid, 1.0))
    steer_raw = np.where(moving, delta / MAX_STEER_RAD, 0.0)
    # rounded to 1e-9 (far below any cell): a constant command then has residuals of exactly 0,
    # not +-1e-16 of float rounding, which the grid (a cell edge at 0) would split into two cells
    return {"acc": np.round(np.clip(acc_raw, -1.0, 1.0), 9), "steer": np.round(np.clip(steer_raw, -1.0, 1.0), 9),
            "acc_raw": acc_raw, "steer_raw": steer_raw}


def valid_runs(valid: np.ndarray, min_length: int) -> List[tuple]:
    """(start, end) of each run of True in valid, end exclusive, at least min_length long."""
    v = np.concatenate([[False], np.asarray(valid, dtype=bool), [False]])
    edges = np.flatnonzero(np.diff(v.astype(np.int8)))
    return [(int(s), int(e)) for s, e in zip(edges[0::2], edges[1::2]) if e - s >= min_length]


def scenario_dt(meta: dict) -> float:
    ts = meta.get("ts")
    if ts is None or len(ts) < 2:
        return DEFAULT_DT_S
    dt = float(np.median(np.diff(np.asarray(ts, dtype=np.float64))))
    if not (math.isfinite(dt) and dt > 0):
        raise LogError(f"metadata.ts gives a time step of {dt!r} s (expected increasing times)")
    return dt


def log_tracks(data, reader, min_length: int, min_speed: float, sdc_only: bool = False) -> dict:
    """The derived commands of a loaded scenario: {"id", "dataset", "dt", "sdc_id", "episodes"
    {label: {"acc", "steer", ...}}, "tracks" [what was used], "left_out" {why: count}}."""
    if not isinstance(data, dict):
        raise LogError(f"not a ScenarioNet scenario: the pickle holds a {type(data).__name__}, expected a "
                       f"dict with keys {reader.ALL_KEYS}")
    missing = [k for k in reader.REQUIRED_KEYS if k not in data]
    if missing:
        raise LogError(f"not a ScenarioNet scenario: missing keys {', '.join(missing)} "
                       f"(expected keys {reader.ALL_KEYS})")
    meta = data["metadata"] if isinstance(data["metadata"], dict) else {}
    tracks_in = data["tracks"]
    if not isinstance(tracks_in, dict):
        raise LogError("not a ScenarioNet scenario: 'tracks' is not a dict")
    num_steps = int(data["length"])
    dt = scenario_dt(meta)
    sdc_id = reader.as_id(meta["sdc_id"]) if meta.get("sdc_id") is not None else None
    episodes, used = {}, []
    left_out = {"not a vehicle": 0, "not the sdc": 0, "no valid run of --min-length steps": 0,
                "shorter runs": 0}
    keyed = {reader.as_id(k): v for k, v in tracks_in.items()}
    for tid in sorted(keyed, key=lambda s: (len(s), s)):
        tr = keyed[tid]
        state = tr.get("state") if isinstance(tr, dict) else None
        if not isinstance(state, dict) or any(k not in state for k in reader.REQUIRED_STATE_KEYS):
            raise LogError(f"track '{tid}' is not a ScenarioNet track: expected state with keys "
                           f"{', '.join(reader.REQUIRED_STATE_KEYS)}")
        is_sdc = tid == sdc_id
        if sdc_only and not is_sdc:
            left_out["not the sdc"] += 1
            continue
        if not is_sdc and str(tr.get("type", "")) != "VEHICLE":
            left_out["not a vehicle"] += 1
            continue
        pos = np.asarray(state["position"], dtype=np.float64)
        vel = np.asarray(state["velocity"], dtype=np.float64)
        heading = np.asarray(state["heading"], dtype=np.float64).reshape(-1)
        valid = np.asarray(state["valid"]).reshape(-1).astype(bool)
        if (pos.ndim != 2 or pos.shape[0] != num_steps or pos.shape[1] < 2 or vel.ndim != 2
                or vel.shape[0] != num_steps or vel.shape[1] < 2 or heading.size != num_steps
                or valid.size != num_steps):
            raise LogError(f"track '{tid}': state arrays must have length {num_steps} (position [T,3], "
                           f"velocity [T,2], heading [T], valid [T])")
        valid = (valid & np.isfinite(pos[:, :2]).all(axis=1) & np.isfinite(vel[:, :2]).all(axis=1)
                 & np.isfinite(heading))
        runs = valid_runs(valid, min_length)
        left_out["shorter runs"] += len(valid_runs(valid, 1)) - len(runs)
        if not runs:
            left_out["no valid run of --min-length steps"] += 1
            continue
        for start, end in runs:
            c = derive_commands(heading[start:end], vel[start:end, :2], dt, min_speed)
            speed = np.hypot(vel[start:end, 0], vel[start:end, 1])
            episodes[f"{tid}:{start}"] = c
            used.append({"id": tid, "sdc": is_sdc, "first_step": start, "last_step": end - 1,
                         "steps": end - start, "commands": end - start - 1,
                         "mean_speed_mps": round(float(speed.mean()), 3),
                         # spread of the commands and of their residuals: white estimation noise
                         # has a residual spread about 1.4 times the commands', smooth driving less
                         "acc_sd": round(float(c["acc"].std()), 4),
                         "acc_residual_sd": round(float(np.diff(c["acc"]).std()), 4),
                         "steer_sd": round(float(c["steer"].std()), 4),
                         "steer_residual_sd": round(float(np.diff(c["steer"]).std()), 4),
                         "acc_clipped": int((np.abs(c["acc_raw"]) > 1.0).sum()),
                         "steer_clipped": int((np.abs(c["steer_raw"]) > 1.0).sum())})
    if not episodes:
        if sdc_only and sdc_id is None:
            raise LogError("no usable track: --sdc-only, and metadata has no 'sdc_id'")
        who = "the sdc track has no" if sdc_only else "no VEHICLE or sdc track has a"
        raise LogError(f"no usable track: {who} run of at least {min_length} valid steps (--min-length; "
                       f"{len(keyed)} track(s) in the file)")
    scenario_id = data.get("id", meta.get("scenario_id", ""))
    return {"id": reader.as_id(scenario_id), "dataset": str(meta.get("dataset", "")), "dt": dt,
            "num_steps": num_steps, "sdc_id": sdc_id, "episodes": episodes, "tracks": used,
            "left_out": left_out}


def read_log(path, min_length: int, min_speed: float, sdc_only: bool = False) -> dict:
    """Reads SCENARIO.pkl with the safe reader and derives its commands (log_tracks). Raises
    LogError with the file in the message."""
    reader = load_reader()
    try:
        data = reader.load_pickle(str(path))
        return log_tracks(data, reader, min_length, min_speed, sdc_only)
    except (reader.ReaderError, LogError) as e:
        raise LogError(f"{path}: {e}") from None
    except (TypeError, ValueError, KeyError, AttributeError, IndexError, OverflowError) as e:
        # plain data (the reader checked that) of the wrong shape somewhere
        raise LogError(f"{path}: not a ScenarioNet scenario ({type(e).__name__}: {e}; expected keys "
                       f"{reader.ALL_KEYS} with ScenarioNet's value types)") from None
    except OSError as e:
        raise LogError(f"{path}: cannot read the file ({e.strerror})") from None


def table_lines(rows) -> List[str]:
    lines = ["| K | windows | absolute cells | residual cells | ratio |", "|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['K']} | {r['windows']} | {r['absolute_cells']} | {r['residual_cells']} | {r['ratio']:.1f} |")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m analysis.log_compactness", description=__doc__.split("\n\n")[0])
    ap.add_argument("scenario", help="a ScenarioNet scenario pickle")
    ap.add_argument("--cell", type=float, default=0.05, help="cell size of the compactness grid, command units (default 0.05)")
    ap.add_argument("--max-k", type=int, default=5, help="longest chain of the compactness table (default 5)")
    ap.add_argument("--min-length", type=int, default=20, help="shortest run of valid steps used, steps (default 20, at least 3)")
    ap.add_argument("--min-speed", type=float, default=1.0, help="speed below which the steering is 0, m/s (default 1)")
    ap.add_argument("--sdc-only", action="store_true", help="the SDC's track only (default: every vehicle track)")
    ap.add_argument("--out", help="folder for log_compactness.{png,pdf,svg,json} (default: nothing written)")
    a = ap.parse_args(argv)
    if not a.cell > 0 or a.max_k < 1 or a.min_length < 3 or not a.min_speed > 0:
        print("analysis.log_compactness: --cell and --min-speed must be > 0, --max-k >= 1 and --min-length >= 3",
              file=sys.stderr)
        return 2
    try:
        log = read_log(a.scenario, a.min_length, a.min_speed, a.sdc_only)
    except LogError as err:
        print(f"analysis.log_compactness: {err}", file=sys.stderr)
        return 2
    rows = tf.compactness(log["episodes"], a.cell, a.max_k)
    n_tracks = len({t["id"] for t in log["tracks"]})
    n_cmd = sum(t["commands"] for t in log["tracks"])
    print(f"scenario {log['id']} ({log['dataset'] or 'unknown dataset'}, dt {log['dt']:.3f} s): "
          f"{n_tracks} track(s), {len(log['tracks'])} run(s), {n_cmd} commands")
    for line in table_lines(rows):
        print(line)
    if a.out:
        dest = Path(a.out)
        title = f"scenario {log['id']}: {n_tracks} logged track(s), {n_cmd} derived commands"
        summary = {"scenario": str(Path(a.scenario).resolve()), "id": log["id"], "dataset": log["dataset"],
                   "dt_s": log["dt"], "num_steps": log["num_steps"], "sdc_id": log["sdc_id"],
                   "cell": a.cell, "max_k": a.max_k, "min_length": a.min_length, "min_speed_mps": a.min_speed,
                   "sdc_only": a.sdc_only, "constants": CONSTANTS, "rows": rows, "tracks": log["tracks"],
                   "left_out": log["left_out"]}
        try:
            written = tf.compactness_figure(log["episodes"], rows, a.cell, dest, name=NAME, suptitle=title)
            (dest / f"{NAME}.json").write_text(json.dumps(summary, indent=2) + "\n")
        except OSError as e:
            print(f"analysis.log_compactness: {dest}: cannot write ({e.strerror or e})", file=sys.stderr)
            return 2
        for p in written + [dest / f"{NAME}.json"]:
            print(f"analysis.log_compactness: wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
