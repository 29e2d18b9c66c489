"""Tests analysis/saliency_figures.py: group shares and the concentration of hand-made saliency
(all on one beam: entropy 0; spread evenly: 1), bad files refused with file:line, and the figures
of a real `lidarad eval --trace-saliency` of a trained agent in traffic over its net (read back
from the SVG text)."""
import json
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from model_run import SOURCE_DIR, traced_run  # noqa: E402

sys.path.insert(0, str(SOURCE_DIR))
from analysis import saliency_figures as sf  # noqa: E402


class Statistics(unittest.TestCase):
    def test_group_shares_and_concentration(self):
        sal = np.zeros((2, sf.OBS_DIM))
        sal[:, 3] = 1.0  # ego state
        sal[:, 12] = 1.0  # navigation
        sal[:, sf.LIDAR_FIRST] = 2.0  # the beam straight ahead
        shares = sf.group_shares(sal)
        self.assertAlmostEqual(shares["ego"], 0.25)
        self.assertAlmostEqual(shares["navigation"], 0.25)
        self.assertAlmostEqual(shares["lidar"], 0.5)
        c = sf.concentration(sal)
        self.assertAlmostEqual(c["entropy"], 0.0)
        self.assertAlmostEqual(c["share_ahead"], 1.0)
        even = np.ones((1, sf.OBS_DIM))
        c = sf.concentration(even)
        self.assertAlmostEqual(c["entropy"], 1.0)
        # beams within 30 degrees of ahead: 0 and 1..20 and 220..239 of 240 (1.5 degrees apart)
        self.assertAlmostEqual(c["share_ahead"], 41 / 240)
        behind = np.zeros((1, sf.OBS_DIM))
        behind[0, sf.LIDAR_FIRST + 120] = 1.0
        self.assertAlmostEqual(sf.concentration(behind)["share_ahead"], 0.0)

    def test_bad_files_are_refused_with_file_and_line(self):
        with tempfile.TemporaryDirectory() as d:
            bad = Path(d) / "bad.csv"
            bad.write_text("seed,step,h0\n1,0,0.5\n")
            with self.assertRaisesRegex(sf.SaliencyError, r"bad.csv:1: not a lidarad eval --trace-saliency file"):
                sf.read_saliency(bad)
            header = ",".join(["seed", "step", "x_m", "y_m", "heading_rad", "speed_kmh", "acc", "steer"]
                              + [f"obs{i}" for i in range(259)] + [f"sal{i}" for i in range(259)])
            bad.write_text(header + "\n1,0,2\n")
            with self.assertRaisesRegex(sf.SaliencyError, r"bad.csv:2: expected 526 values, got 3"):
                sf.read_saliency(bad)
            r = subprocess.run([sys.executable, "-m", "analysis.saliency_figures", f"a={Path(d) / 'missing.csv'}"],
                               cwd=SOURCE_DIR, capture_output=True, text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("cannot read the saliency trace", r.stderr)


class RealTrace(unittest.TestCase):
    def test_figures_of_a_trained_agent_in_traffic(self):
        with tempfile.TemporaryDirectory() as d:
            p = traced_run(Path(d))
            eps = sf.read_saliency(p["saliency"])
            self.assertEqual(sorted(eps), [10000, 10001])
            for e in eps.values():
                self.assertEqual(e["step"][0], 0)
                np.testing.assert_array_equal(e["step"], np.arange(len(e["step"])))
                self.assertTrue((e["sal"] >= 0).all())
                self.assertGreater(e["sal"][:, sf.LIDAR_FIRST:].sum(), 0.0)
            r = subprocess.run([sys.executable, "-m", "analysis.saliency_figures", f"dreamerv3={p['saliency']}",
                                "--net", p["net"], "--traffic", f"dreamerv3={p['traffic']}", "--dest", d],
                               cwd=SOURCE_DIR, capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("| dreamerv3 |", r.stdout)
            for name, texts in (("saliency_bev", ["Policy saliency, seed 10000", "beam saliency", "LiDAR", "nav"]),
                                ("saliency_beams", ["beam angle from the heading", "share of the LiDAR saliency",
                                                    "dreamerv3"])):
                for fmt in sf.FORMATS:
                    self.assertGreater((Path(d) / f"{name}.{fmt}").stat().st_size, 0)
                svg = (Path(d) / f"{name}.svg").read_text()
                for t in texts:
                    self.assertIn(t, svg, f"{name}.svg lacks '{t}'")
            summary = json.loads((Path(d) / "saliency.json").read_text())
            shares = summary["dreamerv3"]["shares"]
            self.assertAlmostEqual(sum(shares.values()), 1.0, places=6)
            r = subprocess.run([sys.executable, "-m", "analysis.saliency_figures", f"dreamerv3={p['saliency']}",
                                "--seed", "4"], cwd=SOURCE_DIR, capture_output=True, text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("no episode of seed 4", r.stderr)


if __name__ == "__main__":
    unittest.main()
