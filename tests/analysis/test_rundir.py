"""Tests analysis/rundir.py, eval_table.py and ladder_table.py on run folders laid out as
`lidarad train` writes them: a half-written last metrics line (a killed run) is skipped, a damaged
line elsewhere is an error naming file and line, an evaluation repeated at one env step (a resumed
run) is listed once, the ladder summary finds the first SR >= 90 % and the lowest SR after it, the
wide table lines curves up by their nominal evaluation steps, and the terminal-head table averages the wm/terminal_* keys in windows of env steps."""
import io
import json
import os
import sys
import tempfile
import unittest
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

SOURCE_DIR = Path(os.environ.get("LIDARAD_SOURCE_DIR", Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(SOURCE_DIR))

from analysis import eval_table, ladder_table, rundir, terminal_heads  # noqa: E402


def ev(step, sr, ret=100.0, speed=30.0):
    return {"type": "eval", "env_step": step, "eval/return": ret, "eval/return_std": 1.0, "eval/success_rate": sr,
            "eval/route_completion": 0.9, "eval/average_speed_kmh": speed}


def write_run(root: Path, name: str, records, tail: str = "") -> Path:
    d = root / name
    d.mkdir(parents=True)
    (d / "metrics.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records) + tail)
    return d


class InTempDir(unittest.TestCase):
    """A test with its own temporary folder, self.root."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.root = Path(self.tmp.name)

    def tearDown(self):
        self.tmp.cleanup()


class RunDirReader(InTempDir):

    def test_half_written_last_line_is_skipped(self):
        d = write_run(self.root, "r", [{"type": "train", "env_step": 10}, ev(20, 1.0)], tail='{"type": "ev')
        self.assertEqual([r["env_step"] for r in rundir.metrics_records(d)], [10, 20])
        self.assertEqual([r["env_step"] for r in rundir.eval_records(d)], [20])

    def test_damaged_line_inside_the_file_names_file_and_line(self):
        d = write_run(self.root, "r", [ev(10, 0.0)], tail="garbage\n" + json.dumps(ev(20, 1.0)) + "\n")
        with self.assertRaisesRegex(rundir.RunDirError, r"metrics\.jsonl:2: not a JSON record"):
            rundir.metrics_records(d)
        d2 = write_run(self.root, "r2", [ev(10, 0.0)], tail="[1, 2]\n" + json.dumps(ev(20, 1.0)) + "\n")
        with self.assertRaisesRegex(rundir.RunDirError, r"metrics\.jsonl:2: expected a JSON object, got list"):
            rundir.metrics_records(d2)

    def test_missing_file_reads_as_no_records(self):
        self.assertEqual(rundir.metrics_records(self.root / "none"), [])


class Tables(InTempDir):

    def test_eval_table_lists_each_step_once_with_the_train_record_before_it(self):
        d = write_run(self.root, "run_a", [{"type": "train", "env_step": 100, "updates": 7, "updates_per_second": 2.5},
                                           ev(100, 0.5), ev(100, 0.5), ev(200, 1.0)])
        lines = eval_table.table([d]).splitlines()
        self.assertEqual(len(lines), 2 + 2)  # header, rule, two evaluations
        self.assertEqual(lines[2], "| run_a | 100 | 100.0 ± 1.0 | 50 | 90.0 | 7 | 2.50 |")
        self.assertTrue(lines[3].startswith("| run_a | 200 |"))

    def test_eval_table_command_refuses_a_folder_without_metrics(self):
        err = io.StringIO()
        with redirect_stderr(err), redirect_stdout(io.StringIO()):
            rc = eval_table.main([str(self.root / "nothing")])
        self.assertEqual(rc, 2)
        self.assertIn("metrics.jsonl: no such file", err.getvalue())

    def test_ladder_summary_first_success_and_lowest_after(self):
        write_run(self.root, "L0/a_s1", [ev(1, 0.0), ev(2, 0.95), ev(3, 0.4), ev(4, 1.0)])
        write_run(self.root, "L0/b_s1", [ev(1, 0.0), ev(2, 0.5)])
        # the lowest speed counts only after 10k env steps: 0.5 km/h at 5k does not, 4.2 at 15k does
        c = [ev(5000, 0.0, speed=0.5), ev(15000, 0.0, speed=4.2), ev(20000, 1.0, speed=38.0)]
        c[2]["eval/steering_delta"] = 0.0412
        write_run(self.root, "L0/c_s1", c)
        text = ladder_table.report(self.root)
        self.assertIn("| L0/a_s1 | 4 | 2 | 40 | 100 | 100 | — |", text)
        self.assertIn("| L0/b_s1 | 2 | — | — | 50 | 50 | — |", text)
        self.assertIn("| L0/c_s1 | 20000 | 20000 | — | 100 | 100 | 4.2 |", text)
        self.assertIn("| 20000 | 100 | 90.0 | 100.0 | 38.0 | 0.041 |", text)
        self.assertIn("| 15000 | 0 | 90.0 | 100.0 | 4.2 | — |", text)
        with self.assertRaises(rundir.RunDirError):
            ladder_table.report(self.root / "empty")

    def test_wide_table_puts_each_evaluation_in_its_nominal_column_and_averages_seeds(self):
        # evaluations land a few steps after their nominal step; 6,250 and 6,361 share column 1
        write_run(self.root, "L1/a_s1", [ev(6361, 0.0, speed=1.5), ev(12500, 0.5), ev(18800, 1.0)])
        write_run(self.root, "L1/a_s2", [ev(6250, 0.2), ev(12600, 0.3, speed=30.0)])
        write_run(self.root, "L1/b", [ev(12550, 0.1, speed=9.5)])
        text = ladder_table.wide(ladder_table.named_runs(self.root / "L1"), 6250)
        lines = text.splitlines()
        self.assertEqual(lines[0], "| run | 6.25k | 12.5k | 18.75k |")
        self.assertIn("| a_s1 | 0 (1.5) | 50 | 100 |", lines)
        self.assertIn("| a_s2 | 20 | 30 |  |", lines)
        self.assertIn("| b |  | 10 (9.5) |  |", lines)
        # the mean over seeds only where both seeds have the column
        self.assertIn("| a_s* (mean of 2) | 10.0 | 40.0 |  |", lines)
        # a run directory given itself is named by its own folder
        self.assertEqual(ladder_table.named_runs(self.root / "L1" / "b"), [("b", self.root / "L1" / "b")])
        err = io.StringIO()
        with redirect_stderr(err), redirect_stdout(io.StringIO()):
            self.assertEqual(ladder_table.main(["--wide", "6250", str(self.root / "none")]), 2)
        self.assertIn("no run directories", err.getvalue())

    def test_kind_reads_a_diagnostic_evaluation_under_the_eval_keys(self):
        def averaged(step, sr, speed):
            return {("eval_averaged/" + k[5:] if k.startswith("eval/") else k): v
                    for k, v in dict(ev(step, sr, speed=speed), type="eval_averaged").items()}
        write_run(self.root, "L1/r_s1", [ev(6250, 0.1), averaged(6250, 0.6, 5.0), ev(12500, 0.2), averaged(12500, 0.9, 31.0)])
        named = ladder_table.named_runs(self.root / "L1")
        self.assertIn("| r_s1 | 10 | 20 |", ladder_table.wide(named, 6250).splitlines())
        self.assertIn("| r_s1 | 60 (5.0) | 90 |", ladder_table.wide(named, 6250, "eval_averaged").splitlines())
        self.assertIn("| r_s1 | 12500 | 12500 | — | 90 | 90 | 31.0 |", ladder_table.report(self.root / "L1", "eval_averaged"))
        out = io.StringIO()
        with redirect_stdout(out):
            self.assertEqual(ladder_table.main(["--kind", "eval_averaged", "--wide", "6250", str(self.root / "L1")]), 0)
        self.assertIn("| r_s1 | 60 (5.0) | 90 |", out.getvalue())
        # --eval-actor's records (the actor, where the recipe evaluates the averaged one) likewise
        def actor(step, sr, speed):
            return {("eval_actor/" + k[5:] if k.startswith("eval/") else k): v
                    for k, v in dict(ev(step, sr, speed=speed), type="eval_actor").items()}
        write_run(self.root, "L1/q_s1", [ev(6250, 0.7), actor(6250, 0.3, 4.0)])
        out = io.StringIO()
        with redirect_stdout(out):
            self.assertEqual(ladder_table.main(["--kind", "eval_actor", "--wide", "6250", str(self.root / "L1" / "q_s1")]), 0)
        self.assertIn("| q_s1 | 30 (4.0) |", out.getvalue())


class TerminalHeads(InTempDir):

    @staticmethod
    def train(step, pred, rows=2.0):
        return {"type": "train", "env_step": step, "wm/terminal_reward_pred": pred,
                "wm/terminal_reward_abs_err": abs(-5.0 - pred), "wm/terminal_p_cont": 0.5, "wm/terminal_rows": rows}

    def test_windows_average_the_records_they_hold(self):
        d = write_run(self.root, "run", [
            {"type": "train", "env_step": 2000, "loss": 1.0},  # before the heads had a terminal row
            self.train(4000, -1.0), self.train(6000, -3.0, rows=4.0), ev(6000, 0.5),
            self.train(12000, -2.0), self.train(14000, -4.0)])
        w = terminal_heads.windows(d, 6000)
        self.assertEqual([(lo, hi) for lo, hi, _ in w], [(0, 6000), (6000, 12000), (12000, 18000)])
        self.assertAlmostEqual(w[0][2]["wm/terminal_reward_pred"], -2.0)
        self.assertAlmostEqual(w[0][2]["wm/terminal_reward_abs_err"], 3.0)
        self.assertAlmostEqual(w[0][2]["wm/terminal_rows"], 3.0)
        self.assertAlmostEqual(w[2][2]["wm/terminal_reward_pred"], -4.0)
        text = terminal_heads.table([d], 6000)
        self.assertIn("| run | 0-6k | -2.00 | 3.00 | 0.50 | 3.00 | — | — |", text)

    def test_survival_columns_average_the_records_that_have_them(self):
        with_alive = [dict(self.train(2000, -1.0), **{"imagine/alive_h": 0.2, "replay/alive_h": 0.9}),
                      dict(self.train(4000, -3.0), **{"imagine/alive_h": 0.4, "replay/alive_h": 0.7}),
                      self.train(5000, -2.0)]  # a record without them counts for the heads only
        d = write_run(self.root, "run", with_alive)
        text = terminal_heads.table([d], 6000)
        self.assertIn("| run | 0-6k | -2.00 | 3.00 | 0.50 | 2.00 | 0.300 | 0.800 |", text)

    def test_command_refuses_a_folder_without_metrics(self):
        (self.root / "empty").mkdir()
        err = io.StringIO()
        with redirect_stderr(err), redirect_stdout(io.StringIO()):
            self.assertEqual(terminal_heads.main([str(self.root / "empty")]), 2)
        self.assertIn("metrics.jsonl: no such file", err.getvalue())


if __name__ == "__main__":
    unittest.main()
