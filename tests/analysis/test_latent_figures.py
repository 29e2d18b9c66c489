"""Tests analysis/latent_figures.py: the correlation of hand-made latents (a copied dimension gives
1, a negated one -1, independent ones near 0, a constant one is left out and counted), bad files
refused with file:line, and the figure of a real `lidarad eval --trace-latent` (read back from
the SVG text)."""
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
from analysis import latent_figures as lf  # noqa: E402


def write_latent(path: Path, latent: np.ndarray):
    with path.open("w") as f:
        f.write("seed,step," + ",".join(f"h{i}" for i in range(latent.shape[1])) + "\n")
        for t, row in enumerate(latent):
            f.write(f"1,{t}," + ",".join(f"{v:.7g}" for v in row) + "\n")


class Correlation(unittest.TestCase):
    def test_copied_negated_independent_and_constant_dimensions(self):
        rng = np.random.default_rng(0)
        a, b = rng.normal(size=4000), rng.normal(size=4000)
        latent = np.stack([a, a, -a, b, np.full(4000, 0.3)], axis=1)
        r = lf.correlation(latent)
        c = r["matrix"]
        self.assertEqual(c.shape, (4, 4))  # the constant dimension is left out
        self.assertEqual(r["constant_dims"], 1)
        np.testing.assert_allclose(np.diag(c), 1.0, atol=1e-9)
        self.assertAlmostEqual(c[0, 1], 1.0, places=9)
        self.assertAlmostEqual(c[0, 2], -1.0, places=9)
        self.assertLess(abs(c[0, 3]), 0.05)
        # off-diagonal |C| of the 4 kept dims: 3 pairs at 1, 3 pairs near 0
        self.assertAlmostEqual(r["mean_abs_offdiag"], 0.5, delta=0.03)
        self.assertAlmostEqual(r["share_abs_offdiag_gt_0.5"], 0.5)

    def test_bad_files_are_refused_with_file_and_line(self):
        with tempfile.TemporaryDirectory() as d:
            bad = Path(d) / "bad.csv"
            bad.write_text("seed,step,x_m\n1,0,3\n")
            with self.assertRaisesRegex(lf.LatentError, r"bad.csv:1: not a lidarad eval --trace-latent file"):
                lf.read_latent(bad)
            bad.write_text("seed,step,h0,h1\n1,0,0.1,0.2\n1,1,0.3\n")
            with self.assertRaisesRegex(lf.LatentError, r"bad.csv:3: expected 4 values, got 3"):
                lf.read_latent(bad)
            bad.write_text("seed,step,h0\n1,0,0.1\n")
            with self.assertRaisesRegex(lf.LatentError, r"at least 2 steps"):
                lf.read_latent(bad)
            r = subprocess.run([sys.executable, "-m", "analysis.latent_figures", f"a={bad}"], cwd=SOURCE_DIR,
                               capture_output=True, text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("analysis.latent_figures:", r.stderr)
            r = subprocess.run([sys.executable, "-m", "analysis.latent_figures", str(bad)], cwd=SOURCE_DIR,
                               capture_output=True, text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("expected LABEL=FILE", r.stderr)


class RealTrace(unittest.TestCase):
    def test_figure_of_a_trained_agents_latent_trace(self):
        with tempfile.TemporaryDirectory() as d:
            p = traced_run(Path(d))
            latent = lf.read_latent(p["latent"])
            self.assertEqual(latent.shape[1], 32)  # deter of the tiny agent
            rng = np.random.default_rng(1)
            shuffled = Path(d) / "independent.csv"
            write_latent(shuffled, rng.normal(size=latent.shape))
            r = subprocess.run([sys.executable, "-m", "analysis.latent_figures", f"dreamerv3={p['latent']}",
                                f"noise={shuffled}", "--dest", d], cwd=SOURCE_DIR, capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("| dreamerv3 |", r.stdout)
            svg = (Path(d) / "latent_correlation.svg").read_text()
            for text in ("Latent cross-correlation", "latent dimension", "normalised cross-correlation", "dreamerv3",
                         "noise"):
                self.assertIn(text, svg)
            summary = json.loads((Path(d) / "latent_correlation.json").read_text())
            self.assertEqual(summary["dreamerv3"]["steps"], latent.shape[0])
            # a learned recurrent state is far more redundant than independent noise
            self.assertGreater(summary["dreamerv3"]["mean_abs_offdiag"], summary["noise"]["mean_abs_offdiag"])


if __name__ == "__main__":
    unittest.main()
