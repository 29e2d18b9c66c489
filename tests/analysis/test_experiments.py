"""Tests analysis/ (experiment.py, run.py, tables.py): bad experiment files are refused with file,
line and key before anything runs; a tiny experiment (2 methods x 2 seeds x 2 test densities, a few
hundred env steps) runs end to end through the local pool, is killed halfway and resumed, and runs
through `mpirun -np 2`; every table cell is the mean of the run folders it cites."""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest
from pathlib import Path

SOURCE_DIR = Path(os.environ.get("LIDARAD_SOURCE_DIR", Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(SOURCE_DIR))
LIDARAD_BIN = os.environ.get("LIDARAD_BIN", str(SOURCE_DIR / "build" / "apps" / "lidarad"))

from analysis import experiment, figures, tables  # noqa: E402

TINY = """name: tiny
methods: [idm-mobil, ppo]
scenarios: [straight]
train_density: 0.0
test_densities: [0.0, 0.1]
seeds: [1, 2]
configs: {{ppo: {ppo_cfg}}}
budgets:
  tiny: {{steps: 300, eval_every: 150, eval_episodes: 1, test_episodes: 2}}
table: {{kind: generalization, metrics: [RW, SR, RC]}}
"""


def runner(*args, **kw):
    kw.setdefault("stdout", subprocess.PIPE)
    return subprocess.Popen([sys.executable, "-m", "analysis.run", *args], cwd=SOURCE_DIR, stderr=subprocess.STDOUT,
                            text=True, **kw)


class ExperimentFiles(unittest.TestCase):
    def setUp(self):
        self.dir = Path(tempfile.mkdtemp(prefix="lidarad-exp-"))

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def refused(self, text, expected):
        f = self.dir / "bad.yaml"
        f.write_text(text)
        with self.assertRaises(experiment.ExperimentError) as ctx:
            experiment.load(f)
        self.assertIn(expected.replace("FILE", str(f)), str(ctx.exception))
        # and the runner starts nothing: exit 2, no run folder
        p = runner(str(f), "--out", str(self.dir / "runs"), "--lidarad", LIDARAD_BIN)
        out = p.communicate(timeout=60)[0]
        self.assertEqual(p.returncode, 2, out)
        self.assertIn("error: " + expected.replace("FILE", str(f)), out)
        self.assertFalse((self.dir / "runs").exists())

    def test_bad_files_name_file_line_and_key(self):
        good = ("name: t\nmethods: [sac]\nscenarios: [straight]\nseeds: [1]\n"
                "budgets:\n  small: {steps: 100}\n")
        self.assertEqual(experiment.load(self._write(good)).methods[0].agent, "sac")
        self.refused(good.replace("[sac]", "[sac, alphago]"), "FILE:2: unknown method 'alphago' in methods")
        self.refused(good.replace("[straight]", "[atlantis]"), "FILE:3: unknown scenario 'atlantis' in scenarios")
        self.refused(good + "densty: 0.2\n", "FILE:7: unknown key 'densty' in the experiment")
        self.refused(good.replace("seeds: [1]", "seeds: []"), "FILE:4: 'seeds' must not be empty")
        self.refused(good.replace("steps: 100", "steps: -5"), "FILE:6: 'budgets.small.steps' must be >= 1, got -5")
        self.refused(good.replace("{steps: 100}", "{steps: 100, evals: 3}"), "FILE:6: unknown key 'evals' in budgets.small")
        self.refused(good + "train_density: 1.5\n", "FILE:7: 'train_density' must be in [0, 1], got 1.5")
        self.refused("name: t\nmethods: [sac\n", "FILE:3: malformed YAML")

    def test_a_budget_may_list_its_own_seeds(self):
        text = ("name: t\nmethods: [sac]\nscenarios: [straight]\nseeds: [1, 2, 3]\n"
                "budgets:\n  small: {steps: 100}\n  session: {steps: 50, seeds: [7]}\n")
        e = experiment.load(self._write(text))
        self.assertEqual(e.seeds_of(e.budget("small")), [1, 2, 3])
        self.assertEqual(e.seeds_of(e.budget("session")), [7])
        from analysis.run import plan
        self.assertEqual([r.seed for r in plan(e, e.budget("session"), self.dir)], [7])
        self.assertEqual([r.seed for r in plan(e, e.budget("small"), self.dir)], [1, 2, 3])
        self.refused(text.replace("seeds: [7]", "seeds: []"), "FILE:7: 'budgets.session.seeds' must not be empty")
        self.refused(text.replace("seeds: [7]", "seeds: [7, 7]"), "FILE:7: 'budgets.session.seeds' must differ")

    def _write(self, text):
        f = self.dir / "good.yaml"
        f.write_text(text)
        return f

    def test_every_paper_experiment_file_is_valid(self):
        files = sorted((SOURCE_DIR / "analysis" / "experiments").glob("*.yaml"))
        self.assertGreaterEqual(len(files), 5)
        for f in files:
            e = experiment.load(f)
            self.assertIn("paper", e.budgets, f)
            self.assertIn("small", e.budgets, f)


class SharedTrainings(unittest.TestCase):
    """Experiments that train the same (agent, options, scenario, density, budget, seed) share one training."""

    def train_dirs(self, name, budget="session"):
        e = experiment.load(SOURCE_DIR / "analysis" / "experiments" / f"{name}.yaml")
        from analysis.run import plan
        return {(r.method.label, r.scenario_name, r.seed): r.train_dir
                for r in plan(e, e.budget(budget), Path("/tmp/lidarad-shared"))}

    def test_table_iv_and_the_curves_reuse_table_ii_trainings(self):
        t2, t4, cu = self.train_dirs("table2_overall"), self.train_dirs("table4_generalization"), self.train_dirs("curves_mixed")
        for m in ["dreamerv3", "r2dreamer", "lidar-ad"]:
            for sc in ["mixed", "roundabout", "t_intersection"]:
                self.assertEqual(t4[(m, sc, 1)], t2[(m, sc, 1)], (m, sc))
        for m in ["sac", "ppo", "dreamerv3", "r2dreamer", "lidar-ad"]:
            self.assertEqual(cu[(m, "mixed", 1)], t2[(m, "mixed", 1)], m)
        self.assertIsNone(t2[("idm-mobil", "mixed", 1)])
        # another budget, seed or scenario is another training
        small = self.train_dirs("table2_overall", "small")
        self.assertNotEqual(small[("dreamerv3", "mixed", 1)], t2[("dreamerv3", "mixed", 1)])
        self.assertNotEqual(small[("dreamerv3", "mixed", 1)], small[("dreamerv3", "mixed", 2)])
        self.assertNotEqual(t2[("dreamerv3", "mixed", 1)], t2[("dreamerv3", "roundabout", 1)])

    def test_a_test_made_from_another_training_does_not_count(self):
        from analysis.run import plan, test_commands
        e = experiment.load(SOURCE_DIR / "analysis" / "experiments" / "table2_overall.yaml")
        out = Path(tempfile.mkdtemp(prefix="lidarad-stale-"))
        try:
            run = [r for r in plan(e, e.budget("session"), out) if r.method.label == "dreamerv3" and r.scenario_name == "mixed"][0]
            t = run.test_dir(0.2)
            t.mkdir(parents=True)
            (t / "summary.json").write_text('{"reward": {"mean": 1.0}}')
            for evaluated, counts in [(out / "_train" / "mixed" / "dreamerv3_0000000000_s1", False),
                                      (run.train_dir, True)]:
                (t / "config.yaml").write_text(f"command: eval\ncheckpoint: {evaluated}\n")
                self.assertEqual(run.test_summary(0.2) is not None, counts, evaluated)
                self.assertEqual(run.done(), counts)
                self.assertEqual(len(test_commands(run, "lidarad")), 0 if counts else 1)
        finally:
            shutil.rmtree(out, ignore_errors=True)

    def test_the_k_sweep_shares_only_its_default_horizon_with_table_iii(self):
        t3, k = self.train_dirs("table3_ablation"), self.train_dirs("arccl_horizon")
        self.assertEqual(k[("K10", "mixed", 1)], t3[("lidar-ad", "mixed", 1)])
        others = {k[(label, "mixed", 1)] for label in ["K1", "K5", "K15"]} | {t3[(m, "mixed", 1)] for m in
                  ["lidar-ad", "lidar-ad-no-dlir", "lidar-ad-no-resact", "lidar-ad-no-rawm-emb", "lidar-ad-no-arc"]}
        self.assertEqual(len(others), 8)  # three horizons and five ablation trainings, all apart


class ProgressEta(unittest.TestCase):
    def test_eta_weighs_each_remaining_run_by_the_mean_of_its_method(self):
        from analysis.run import Progress, Run
        e = experiment.load(SOURCE_DIR / "analysis" / "experiments" / "table2_overall.yaml")
        b = e.budget("session")
        from analysis.run import plan
        runs = [r for r in plan(e, b, Path(tempfile.gettempdir()) / "lidarad-eta") if r.method.label in ("sac", "dreamerv3")]
        self.assertEqual(len(runs), 8)  # 2 methods x 4 scenarios
        p = Progress(runs, total=8, workers=2, quiet=True)
        self.assertIsNone(p.eta())  # nothing finished: no estimate
        sac = [r for r in runs if r.method.label == "sac"]
        dv3 = [r for r in runs if r.method.label == "dreamerv3"]
        p.start()
        p.end(sac[0], True, 10.0)
        # 7 left (3 sac, 4 dreamerv3), only sac measured: 7 x 10 s over 2 workers
        self.assertAlmostEqual(p.eta(), 35.0)
        p.start()
        p.end(dv3[0], True, 100.0)
        # 3 sac at 10 s and 3 dreamerv3 at 100 s over 2 workers
        self.assertAlmostEqual(p.eta(), (3 * 10 + 3 * 100) / 2)
        p.start()
        p.end(dv3[1], False, 5.0)  # a failure counts as finished, not as a duration
        self.assertAlmostEqual(p.eta(), (3 * 10 + 2 * 100) / 2)
        self.assertEqual((p.done, p.failed), (2, 1))
        self.assertIsInstance(sac[0], Run)


class PercentAxes(unittest.TestCase):
    def test_density_bars_of_an_all_zero_sr_keep_the_0_to_100_scale(self):
        # a session table where no method succeeds: the axis must still read as percentages
        t = {"experiment": "zeros", "columns": [["a", "SR"], ["b", "SR"]],
             "rows": [{"name": ["mixed", "0.1"], "cells": [{"mean": 0.0}, {"mean": 0.0}]},
                      {"name": ["mixed", "0.2"], "cells": [{"mean": 0.0}, {"mean": 0.0}]}]}
        with tempfile.TemporaryDirectory() as d:
            written = figures.density(t, Path(d))
            svg = next(p for p in written if p.suffix == ".svg").read_text()
        self.assertIn(">100<", svg)
        self.assertNotIn(">−0.04<", svg)


class TinyExperiment(unittest.TestCase):
    def setUp(self):
        self.dir = Path(tempfile.mkdtemp(prefix="lidarad-exp-run-"))
        cfg = self.dir / "ppo.yaml"
        cfg.write_text("hidden_sizes: [16, 16]\nrollout_length: 64\nminibatch_size: 32\nnum_epochs: 2\n")
        self.file = self.dir / "tiny.yaml"
        self.file.write_text(TINY.format(ppo_cfg=cfg))

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def check_table(self, out_root):
        e = experiment.load(self.file)
        t = tables.build(e, e.budget(None), out_root)
        self.assertEqual(len(t["rows"]), 2)  # straight at 0.0 and 0.1
        cells = 0
        for row in t["rows"]:
            for c in row["cells"]:
                self.assertEqual(c["missing"], [])
                self.assertEqual(len(c["runs"]), 2)  # two seeds
                key, scale = experiment.METRICS[c["metric"]]
                vals = [json.loads((Path(d) / "summary.json").read_text())[key]["mean"] * scale for d in c["runs"]]
                self.assertAlmostEqual(c["mean"], sum(vals) / len(vals), places=9)
                self.assertLessEqual(c["ci95"][0], c["mean"] + 1e-12)
                self.assertGreaterEqual(c["ci95"][1], c["mean"] - 1e-12)
                cells += 1
        self.assertEqual(cells, 2 * 2 * 3)
        md, tex = tables.markdown(t), tables.latex(t)
        self.assertIn("| straight 0 |", md)
        self.assertIn(r"\cmidrule(lr){3-5}", tex)
        self.assertIn(r"\toprule", tex)

    def check_figures(self, out_root):
        import matplotlib.image
        e = experiment.load(self.file)
        dest = self.dir / "figures"
        written = figures.make_all(e, e.budget(None), out_root, dest)
        self.assertEqual(sorted(p.name for p in written if p.suffix == ".png"), ["curves_straight.png", "density.png"])
        for name, texts in [("curves_straight", ["env steps", "evaluation return", "success rate (%)", "ppo (2 seeds)"]),
                            ("density", ["straight 0", "straight 0.1", "idm-mobil", "ppo", "SR (%)"])]:
            png = matplotlib.image.imread(dest / f"{name}.png")
            self.assertEqual(png.ndim, 3)
            self.assertGreater(png.shape[1], 300)
            self.assertGreater(float(png.std()), 0.01)  # not blank
            svg = (dest / f"{name}.svg").read_text()
            for text in texts:
                self.assertIn(f">{text}<", svg.replace("&gt;", ">"), f"{name}: no text '{text}'")
            self.assertTrue((dest / f"{name}.pdf").read_bytes().startswith(b"%PDF"))

    def test_local_pool_killed_halfway_resumes_and_tables_cite_their_runs(self):
        out = self.dir / "runs"
        args = [str(self.file), "--out", str(out), "--lidarad", LIDARAD_BIN, "--jobs", "1"]
        p = runner(*args, start_new_session=True, stdout=subprocess.DEVNULL)
        # kill the whole runner (and its lidarad) once some runs are done and the rest are not
        t0 = time.time()
        while True:
            done = list(out.glob("tiny/tiny/straight/*/test_d0.1/summary.json"))
            if len(done) >= 1 or p.poll() is not None:
                break
            self.assertLess(time.time() - t0, 600, "no run finished")
            time.sleep(0.05)
        self.assertIsNone(p.poll(), "the experiment finished before it could be killed")
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()
        p = runner(*args)
        text = p.communicate(timeout=900)[0]
        self.assertEqual(p.returncode, 0, text)
        self.assertRegex(text, r"4 runs, [1-3] already done")
        self.assertIn("[experiment] runs 4/4 done, 0 running, 0 failed", text)
        for d in ["idm-mobil_s1", "idm-mobil_s2", "ppo_s1", "ppo_s2"]:
            for dens in ["0", "0.1"]:
                self.assertTrue((out / "tiny/tiny/straight" / d / f"test_d{dens}" / "summary.json").is_file(), d)
        # a third invocation has nothing left to do
        p = runner(*args)
        text = p.communicate(timeout=120)[0]
        self.assertIn("4 runs, 4 already done", text)
        self.check_table(out)
        p = subprocess.run([sys.executable, "-m", "analysis.tables", str(self.file), "--out-root", str(out)],
                           cwd=SOURCE_DIR, capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        self.check_figures(out)
        manifest = json.loads((out / "tiny" / "tiny" / "manifest.json").read_text())
        self.assertEqual(manifest["rows"][0]["cells"][0]["runs"][0],
                         str(out / "tiny/tiny/straight/idm-mobil_s1/test_d0"))

    def test_mpirun_shares_the_runs_between_two_ranks(self):
        mpirun = shutil.which("mpirun")
        if mpirun is None:
            if os.environ.get("CI") == "true":
                self.fail("mpirun is missing (Debian: openmpi-bin; scripts/setup.sh installs it)")
            self.skipTest("mpirun is missing (Debian: openmpi-bin)")
        out = self.dir / "runs"
        env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                   OMPI_MCA_rmaps_base_oversubscribe="1")
        p = subprocess.run([mpirun, "-np", "2", sys.executable, "-m", "analysis.run", str(self.file), "--out", str(out),
                            "--lidarad", LIDARAD_BIN, "--jobs", "1"], cwd=SOURCE_DIR, env=env, capture_output=True,
                           text=True, timeout=900)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        self.assertIn("(shard 0/2)", p.stdout)
        self.assertIn("(shard 1/2)", p.stdout)
        self.check_table(out)


if __name__ == "__main__":
    unittest.main()
