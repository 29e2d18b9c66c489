"""Tests analysis/trace_figures.py: the compactness counts on hand-made command sequences (exact
cell counts), the figures of a real `lidarad eval --trace` of IDM+MOBIL in traffic with the lanes
of its SUMO net and the vehicles of `--trace-traffic` (read back from the SVG text: titles, axis
labels, legend), and bad traces refused with file:line."""
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np

SOURCE_DIR = Path(os.environ.get("LIDARAD_SOURCE_DIR", Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(SOURCE_DIR))
LIDARAD_BIN = os.environ.get("LIDARAD_BIN", str(SOURCE_DIR / "build" / "apps" / "lidarad"))

from analysis import trace_figures as tf  # noqa: E402

HEADER = "seed,step,x_m,y_m,heading_rad,speed_kmh,acc,steer,reward,route_completion,lane,termination\n"


def episode(acc, steer):
    n = len(acc)
    return {"step": np.arange(1, n + 1, dtype=float), "x_m": np.arange(n, dtype=float), "y_m": np.zeros(n),
            "speed_kmh": np.full(n, 10.0), "acc": np.asarray(acc, float), "steer": np.asarray(steer, float)}


class Compactness(unittest.TestCase):
    def test_a_ramp_occupies_many_absolute_cells_and_one_residual_cell(self):
        # throttle rising by 0.01 per step from 0.005 over 100 steps: 20 absolute cells of 0.05
        # (0.005 .. 0.995), one residual cell (every difference is 0.01)
        acc = 0.005 + 0.01 * np.arange(100)
        rows = tf.compactness({1: episode(acc, np.zeros(100))}, cell=0.05, max_k=2)
        self.assertEqual(rows[0]["windows"], 99)
        self.assertEqual(rows[0]["absolute_cells"], 20)
        self.assertEqual(rows[0]["residual_cells"], 1)
        self.assertAlmostEqual(rows[0]["ratio"], 20.0)
        self.assertEqual(rows[1]["windows"], 98)
        self.assertEqual(rows[1]["residual_cells"], 1)  # a 2-step chain of equal residuals is one cell

    def test_bang_bang_commands_are_not_compact(self):
        # alternating full left / full right: 2 absolute cells, 2 residual cells (+2 and -2)
        steer = np.where(np.arange(50) % 2 == 0, 1.0, -1.0)
        rows = tf.compactness({1: episode(np.zeros(50), steer)}, cell=0.05, max_k=1)
        self.assertEqual(rows[0]["absolute_cells"], 2)
        self.assertEqual(rows[0]["residual_cells"], 2)
        self.assertAlmostEqual(rows[0]["ratio"], 1.0)


class BadTraces(unittest.TestCase):
    def run_main(self, text, *extra):
        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "trace.csv"
            p.write_text(text)
            r = subprocess.run([sys.executable, "-m", "analysis.trace_figures", str(p), "--dest", d, *extra],
                               cwd=SOURCE_DIR, capture_output=True, text=True)
            return r.returncode, r.stderr

    def test_missing_columns_bad_numbers_and_unknown_seeds_are_refused(self):
        rc, err = self.run_main("seed,step,x\n1,2,3\n")
        self.assertEqual(rc, 2)
        self.assertIn("trace.csv:1: not a lidarad eval --trace file: no column(s)", err)
        rc, err = self.run_main(HEADER + "1,1,0,0,0,5,0.1,0,0,0,0,none\n1,2,0,0,0,five,0.1,0,0,0,0,none\n")
        self.assertEqual(rc, 2)
        self.assertIn("trace.csv:3: expected numbers", err)
        rc, err = self.run_main(HEADER + "1,1,0,0,0,5,0.1,0,0,0,0,none\n1,2,0,0,0,5,0.1,0,0,0,0,none\n", "--seeds", "7")
        self.assertEqual(rc, 2)
        self.assertIn("no episode of seed(s) 7", err)
        rc, err = self.run_main(HEADER)
        self.assertEqual(rc, 2)
        self.assertIn("holds no steps", err)
        with tempfile.TemporaryDirectory() as d:
            bad = Path(d) / "traffic.csv"
            bad.write_text("seed,step,vehicle,x_m,y_m\n1,1,0,2.0,oops\n")
            rc, err = self.run_main(HEADER + "1,1,0,0,0,5,0.1,0,0,0,0,none\n1,2,0,0,0,5,0.1,0,0,0,0,none\n", "--traffic", str(bad))
            self.assertEqual(rc, 2)
            self.assertIn("traffic.csv:2: expected numbers", err)


@unittest.skipUnless(Path(LIDARAD_BIN).is_file(), f"{LIDARAD_BIN} not built")
class RealTrace(unittest.TestCase):
    def test_figures_of_an_idm_mobil_trace_with_its_net(self):
        env = dict(os.environ, SUMO_HOME=os.environ.get("SUMO_HOME", "/usr/share/sumo"))
        scenario = str(SOURCE_DIR / "scenarios" / "straight.yaml")
        with tempfile.TemporaryDirectory() as d:
            trace, traffic = Path(d) / "trace.csv", Path(d) / "traffic.csv"
            subprocess.run([LIDARAD_BIN, "eval", "--policy", "idm-mobil", "--scenario", scenario, "--density", "0.3",
                            "--episodes", "1", "--trace", str(trace), "--trace-traffic", str(traffic)], check=True, env=env,
                           capture_output=True)
            shown = subprocess.run([LIDARAD_BIN, "scenarios", "show", scenario, "--seeds", "10000"], check=True, env=env,
                                   capture_output=True, text=True).stdout
            net = next(line.split(" net ", 1)[1].strip() for line in shown.splitlines() if " net " in line)
            self.assertTrue(tf.read_traffic(traffic, {10000}), "no background vehicle in the traffic trace")
            r = subprocess.run([sys.executable, "-m", "analysis.trace_figures", str(trace), "--net", net, "--traffic",
                                str(traffic), "--dest", d],
                               cwd=SOURCE_DIR, capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("| 1 |", r.stdout)  # the compactness table
            for name, texts in (("control_profiles", ["Control profiles", "time (s)", "steering", "speed (km/h)"]),
                                ("trajectories", ["bird's-eye view", "x (m)", "y (m)", "speed (km/h)", "traffic"]),
                                ("compactness", ["chain length K (steps)", "absolute / residual cells"])):
                for fmt in tf.FORMATS:
                    self.assertGreater((Path(d) / f"{name}.{fmt}").stat().st_size, 0, f"{name}.{fmt}")
                svg = (Path(d) / f"{name}.svg").read_text()
                for t in texts:
                    self.assertTrue(t in svg, f"{name}.svg lacks the text '{t}'")
            # IDM+MOBIL on a straight road: smooth commands, so the residuals occupy fewer cells
            episodes = tf.read_trace(trace)
            self.assertGreater(tf.compactness(episodes, 0.05, 1)[0]["ratio"], 1.5)


if __name__ == "__main__":
    unittest.main()
