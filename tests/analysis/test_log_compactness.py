"""Tests analysis/log_compactness.py: the commands derived from synthetic kinematics (a circle at
constant speed, also across the heading's +-pi wrap; constant acceleration and braking on a line; a
car at rest) against their analytic values, the constants against cosim/ego_vehicle.h, the
compactness of a constant command (one residual cell), the real Waymo scenario of ../shared/data
(tracks found, window counts bounding both cell counts, the ego's residual chains in fewer cells at
K = 1, the CLI's table, figure and JSON) and the CLI's refusals (missing file, refused pickle, a
pickle that is not a scenario, no usable track: exit 2 with the file named)."""
import json
import math
import os
import pickle
import re
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np

SOURCE_DIR = Path(os.environ.get("LIDARAD_SOURCE_DIR", Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(SOURCE_DIR))

from analysis import log_compactness as lc  # noqa: E402
from analysis import trace_figures as tf  # noqa: E402

WAYMO = SOURCE_DIR.parent / "shared" / "data" / "scenarionet" / "sd_waymo_v1.2_eb4b91b10ca94ff2.pkl"
DT = 0.1


def circle(speed, radius, n, h0=0.0, left=True):
    """Heading (wrapped into [-pi, pi), as a log stores it) and velocity [n, 2] of a car driving a
    circle at constant speed."""
    omega = (1.0 if left else -1.0) * speed / radius
    h = h0 + omega * DT * np.arange(n)
    vel = speed * np.stack([np.cos(h), np.sin(h)], axis=1)
    return np.arctan2(np.sin(h), np.cos(h)), vel


def line(v0, accel, n, heading=0.3):
    v = v0 + accel * DT * np.arange(n)
    return np.full(n, heading), np.stack([v * math.cos(heading), v * math.sin(heading)], axis=1)


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "analysis.log_compactness", *map(str, args)],
                          cwd=SOURCE_DIR, capture_output=True, text=True, timeout=300)


def scenario(tracks, length, sdc_id="0", ts=True):
    """A ScenarioNet-layout dict of the given tracks {id: (type, heading, velocity, valid)}, in
    float64 (ScenarioNet writes float32, whose rounding would make a constant acceleration vary by
    ~1e-5 and its residuals straddle the cell edge at 0)."""
    out = {}
    for tid, (kind, h, vel, valid) in tracks.items():
        pos = np.zeros((length, 3))
        pos[:, :2] = np.cumsum(vel, axis=0) * DT
        out[tid] = {"type": kind, "state": {"position": pos, "heading": np.asarray(h, np.float64),
                                            "velocity": np.asarray(vel, np.float64),
                                            "valid": np.asarray(valid, bool)}, "metadata": {}}
    meta = {"sdc_id": sdc_id, "dataset": "synthetic", "scenario_id": "synthetic-1"}
    if ts:
        meta["ts"] = np.arange(length) * DT
    return {"id": "synthetic-1", "version": "test", "length": length, "metadata": meta, "tracks": out,
            "dynamic_map_states": {}, "map_features": {}}


class DerivedCommands(unittest.TestCase):
    def test_a_circle_at_constant_speed_is_the_bicycle_steering_angle_and_no_acceleration(self):
        speed, radius = 10.0, 25.0
        for left in (True, False):
            h, vel = circle(speed, radius, 60, h0=2.5 if left else -2.5, left=left)
            self.assertTrue((np.abs(np.diff(h)) > math.pi).any(), "the heading does not cross +-pi")
            c = lc.derive_commands(h, vel, DT, 1.0)
            want = (1 if left else -1) * math.atan(lc.WHEELBASE / radius) / math.radians(40.0)
            self.assertEqual(len(c["steer"]), 59)
            np.testing.assert_allclose(c["steer"], want, atol=1e-8)
            np.testing.assert_allclose(c["acc"], 0.0, atol=1e-9)

    def test_constant_acceleration_and_braking_on_a_line(self):
        h, vel = line(5.0, 1.5, 40)
        c = lc.derive_commands(h, vel, DT, 1.0)
        np.testing.assert_allclose(c["acc"], 1.5 / lc.MAX_ACCEL, atol=1e-8)
        np.testing.assert_allclose(c["steer"], 0.0, atol=1e-12)
        h, vel = line(20.0, -3.0, 40)
        c = lc.derive_commands(h, vel, DT, 1.0)
        np.testing.assert_allclose(c["acc"], -3.0 / lc.MAX_BRAKE, atol=1e-8)
        h, vel = line(0.0, 20.0, 10)  # beyond the car's engine: clipped, counted as raw > 1
        c = lc.derive_commands(h, vel, DT, 1.0)
        np.testing.assert_allclose(c["acc"], 1.0)
        self.assertTrue((c["acc_raw"] > 1.0).all())

    def test_a_car_at_rest_has_no_steering_whatever_its_heading_noise(self):
        rng = np.random.default_rng(3)
        h = 1.0 + 0.02 * rng.standard_normal(30)
        vel = 0.05 * rng.standard_normal((30, 2))  # below --min-speed
        c = lc.derive_commands(h, vel, DT, 1.0)
        np.testing.assert_array_equal(c["steer"], 0.0)
        # the same heading noise at speed is steering
        c = lc.derive_commands(h, np.tile([[5.0, 0.0]], (30, 1)), DT, 1.0)
        self.assertGreater(np.abs(c["steer"]).max(), 0.0)

    def test_a_constant_command_is_one_residual_cell(self):
        h, vel = circle(12.0, 40.0, 80)  # constant steering, no acceleration
        h2, vel2 = line(2.0, 1.0, 50)    # constant throttle, no steering
        eps = {"c": lc.derive_commands(h, vel, DT, 1.0), "l": lc.derive_commands(h2, vel2, DT, 1.0)}
        rows = tf.compactness(eps, 0.05, 3)
        self.assertEqual(rows[0]["windows"], 78 + 48)
        self.assertEqual(rows[0]["absolute_cells"], 2)
        self.assertEqual(rows[0]["residual_cells"], 1)
        self.assertEqual(rows[2]["residual_cells"], 1)

    def test_constants_are_the_ego_model_of_cosim_ego_vehicle_h(self):
        header = (SOURCE_DIR / "cosim" / "ego_vehicle.h").read_text()
        defaults = {m.group(1): float(m.group(2))
                    for m in re.finditer(r"double (\w+) = ([-+0-9.eE]+);", header)}
        for name, value in (("mass", lc.EGO_MASS_KG), ("max_engine_force", lc.EGO_MAX_ENGINE_FORCE_N),
                            ("max_brake_force", lc.EGO_MAX_BRAKE_FORCE), ("brake_impulse_dt", lc.EGO_BRAKE_IMPULSE_DT_S),
                            ("friction", lc.EGO_FRICTION), ("gravity", lc.EGO_GRAVITY),
                            ("front_axle", lc.EGO_FRONT_AXLE_M), ("rear_axle", lc.EGO_REAR_AXLE_M),
                            ("max_steering_deg", lc.EGO_MAX_STEERING_DEG)):
            self.assertIn(name, defaults, f"EgoVehicleParams::{name} not found in cosim/ego_vehicle.h")
            self.assertEqual(defaults[name], value, f"EgoVehicleParams::{name}")
        self.assertAlmostEqual(lc.MAX_ACCEL, 2.909, places=3)
        self.assertAlmostEqual(lc.MAX_BRAKE, 8.829, places=3)
        self.assertAlmostEqual(lc.WHEELBASE, 2.469, places=6)


class SyntheticScenario(unittest.TestCase):
    def test_runs_vehicles_and_the_cli_outputs(self):
        n = 60
        h, vel = circle(8.0, 30.0, n)
        valid = np.ones(n, bool)
        gappy = valid.copy()
        gappy[25] = False  # runs of 25 and 34 steps: only the second is used at --min-length 30
        hl, vl = line(3.0, 0.5, n)
        data = scenario({"0": ("VEHICLE", h, vel, valid), "7": ("VEHICLE", hl, vl, gappy),
                         "9": ("PEDESTRIAN", hl, vl, valid)}, n)
        with tempfile.TemporaryDirectory() as d:
            pkl = Path(d) / "synthetic.pkl"
            pkl.write_bytes(pickle.dumps(data, protocol=4))
            log = lc.read_log(pkl, 30, 1.0)
            self.assertEqual([(t["id"], t["first_step"], t["steps"]) for t in log["tracks"]],
                             [("0", 0, 60), ("7", 26, 34)])
            self.assertTrue(log["tracks"][0]["sdc"])
            self.assertEqual(log["left_out"]["not a vehicle"], 1)
            self.assertEqual(log["left_out"]["shorter runs"], 1)
            self.assertAlmostEqual(log["dt"], DT, places=6)
            r = run_cli(pkl, "--min-length", 30, "--max-k", 2, "--out", d)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("| 1 | 90 | 2 | 1 | 2.0 |", r.stdout)  # 58 + 32 windows; one residual cell
            summary = json.loads((Path(d) / "log_compactness.json").read_text())
            self.assertEqual(summary["id"], "synthetic-1")
            self.assertEqual([row["residual_cells"] for row in summary["rows"]], [1, 1])
            self.assertEqual(summary["constants"]["wheelbase_m"], lc.WHEELBASE)
            for fmt in ("png", "pdf", "svg"):
                self.assertGreater((Path(d) / f"log_compactness.{fmt}").stat().st_size, 0, fmt)
            # without ts the log's 10 Hz is assumed
            data["metadata"].pop("ts")
            pkl.write_bytes(pickle.dumps(data, protocol=4))
            self.assertEqual(lc.read_log(pkl, 30, 1.0)["dt"], lc.DEFAULT_DT_S)


class Refusals(unittest.TestCase):
    def check_refused(self, path, *texts, args=()):
        r = run_cli(path, *args)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertEqual(r.stdout, "")
        self.assertIn(f"analysis.log_compactness: {path}: ", r.stderr)
        for t in texts:
            self.assertIn(t, r.stderr)
        self.assertNotIn("Traceback", r.stderr)

    def test_missing_file_refused_pickles_and_non_scenarios_exit_2(self):
        with tempfile.TemporaryDirectory() as d:
            d = Path(d)
            self.check_refused(d / "nothing.pkl", "no such file")
            (d / "list.pkl").write_bytes(pickle.dumps([1, 2, 3], protocol=4))
            self.check_refused(d / "list.pkl", "not a ScenarioNet scenario", "list")
            (d / "dict.pkl").write_bytes(pickle.dumps({"tracks": {}}, protocol=4))
            self.check_refused(d / "dict.pkl", "not a ScenarioNet scenario", "missing keys")
            (d / "text.pkl").write_text("not a pickle\n")
            self.check_refused(d / "text.pkl", "not a pickle")
            # a pickle that names a callable: refused by the safe reader before anything runs
            (d / "evil.pkl").write_bytes(pickle.dumps({"length": os.getcwd}, protocol=4))
            self.check_refused(d / "evil.pkl", "refused pickle")
            n = 10  # every track shorter than --min-length
            h, vel = line(3.0, 0.0, n)
            (d / "short.pkl").write_bytes(pickle.dumps(scenario({"0": ("VEHICLE", h, vel, np.ones(n, bool))}, n), protocol=4))
            self.check_refused(d / "short.pkl", "no usable track")


@unittest.skipUnless(WAYMO.is_file() or os.environ.get("CI") == "true",
                     f"{WAYMO} is missing (../shared/data; required in CI)")
class RealScenario(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not WAYMO.is_file():
            raise AssertionError(f"{WAYMO} is missing (../shared/data is required in CI)")
        cls.log = lc.read_log(WAYMO, 20, 1.0)
        cls.rows = tf.compactness(cls.log["episodes"], 0.05, 5)

    def test_tracks_are_found_and_windows_bound_both_counts(self):
        ids = {t["id"] for t in self.log["tracks"]}
        self.assertIn(self.log["sdc_id"], ids)
        self.assertGreaterEqual(len(ids), 20)  # 45 vehicle tracks in the file, most long enough
        self.assertLessEqual(len(ids), 45)
        self.assertTrue(all(t["steps"] >= 20 for t in self.log["tracks"]))
        self.assertEqual([r["K"] for r in self.rows], [1, 2, 3, 4, 5])
        for r in self.rows:
            self.assertLessEqual(r["absolute_cells"], r["windows"])
            self.assertLessEqual(r["residual_cells"], r["windows"])
            self.assertGreater(r["residual_cells"], 1)
        commands = sum(t["commands"] for t in self.log["tracks"])
        self.assertEqual(self.rows[0]["windows"], commands - len(self.log["tracks"]))

    def test_the_egos_residual_chains_occupy_fewer_cells_at_k1(self):
        # the logging car's own track (21 absolute cells, 8 residual ones); the perceived tracks'
        # differenced speeds are noisy enough that on all 39 tracks the residuals take more cells
        # (226 / 330, docs/experiments.md), so the claim is checked on the ego's driving
        sdc = lc.read_log(WAYMO, 20, 1.0, sdc_only=True)
        self.assertEqual([t["id"] for t in sdc["tracks"]], [self.log["sdc_id"]])
        rows = tf.compactness(sdc["episodes"], 0.05, 1)
        self.assertLess(rows[0]["residual_cells"], rows[0]["absolute_cells"])

    def test_cli_prints_the_table_and_writes_the_figure_and_json(self):
        with tempfile.TemporaryDirectory() as d:
            r = run_cli(WAYMO, "--out", d)
            self.assertEqual(r.returncode, 0, r.stderr)
            for row in self.rows:
                self.assertIn(f"| {row['K']} | {row['windows']} | {row['absolute_cells']} | {row['residual_cells']} |",
                              r.stdout)
            summary = json.loads((Path(d) / "log_compactness.json").read_text())
            self.assertEqual(summary["id"], "eb4b91b10ca94ff2")
            self.assertEqual(summary["rows"], json.loads(json.dumps(self.rows)))
            self.assertEqual(len(summary["tracks"]), len(self.log["tracks"]))
            self.assertEqual(summary["constants"]["max_steering_deg"], 40.0)
            for fmt in ("png", "pdf"):
                self.assertGreater((Path(d) / f"log_compactness.{fmt}").stat().st_size, 0, fmt)
            svg = (Path(d) / "log_compactness.svg").read_text()
            for t in ("chain length K (steps)", "absolute / residual cells", "eb4b91b10ca94ff2"):
                self.assertTrue(t in svg, f"log_compactness.svg lacks the text '{t}'")


if __name__ == "__main__":
    unittest.main()
