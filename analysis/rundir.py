"""Reading the run directories `lidarad train` and `lidarad eval` write (docs/training.md):

    train run  DIR/config.yaml, metrics.jsonl (train and eval records), episodes.csv,
               checkpoints/latest -> checkpoints/step_N/{trainer.json, checksums.json, agent/}
    eval run   DIR/config.yaml, episodes.csv, summary.json (each metric's mean and std)
"""
import json
from pathlib import Path
from typing import Dict, List, Optional

import yaml


def latest_checkpoint_step(run_dir) -> int:
    """The env step of the run's latest complete checkpoint, 0 when it has none."""
    d = Path(run_dir) / "checkpoints"
    try:
        name = (d / "latest").read_text().split()[0]
        return int(json.loads((d / name / "trainer.json").read_text())["env_steps"])
    except (OSError, IndexError, ValueError, KeyError):
        return 0


def train_config(run_dir) -> dict:
    return yaml.safe_load((Path(run_dir) / "config.yaml").read_text())


class RunDirError(ValueError):
    """A run directory's file that cannot be read as lidarad writes it (the message names file:line)."""


def metrics_records(run_dir) -> List[dict]:
    """Every record of a train run's metrics.jsonl, in order ([] when the file does not exist).
    A last line that is not JSON is the half-written record of a killed run and is skipped; any
    other line that is not a JSON object is a RunDirError naming file and line."""
    path = Path(run_dir) / "metrics.jsonl"
    if not path.is_file():
        return []
    lines = path.read_text().splitlines()
    out = []
    for line_no, line in enumerate(lines, 1):
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as e:
            if line_no == len(lines):
                break
            raise RunDirError(f"{path}:{line_no}: not a JSON record ({e})") from None
        if not isinstance(rec, dict):
            raise RunDirError(f"{path}:{line_no}: expected a JSON object, got {type(rec).__name__}")
        out.append(rec)
    return out


def train_run_records(run_dir) -> List[dict]:
    """metrics_records() of a directory that must be a train run: a RunDirError when it has no
    metrics.jsonl."""
    path = Path(run_dir) / "metrics.jsonl"
    if not path.is_file():
        raise RunDirError(f"{path}: no such file (expected a lidarad train run directory)")
    return metrics_records(run_dir)


def eval_records(run_dir, kind: str = "eval") -> List[dict]:
    """The evaluation records of a train run's metrics.jsonl, in order (type `kind`)."""
    return [rec for rec in metrics_records(run_dir) if rec.get("type") == kind]


def summary(eval_dir) -> Optional[Dict]:
    """summary.json of an eval run, None when the evaluation has not finished."""
    p = Path(eval_dir) / "summary.json"
    return json.loads(p.read_text()) if p.is_file() else None


def normalized_auc(records: List[dict], budget_steps: int, key: str = "eval/success_rate") -> float:
    """The area under the curve of `key` (by default the success rate in [0, 1]) against env steps
    over [0, budget_steps], divided by budget_steps: 1 for a run that succeeds from the start, 0
    for one that never does. The curve starts at 0 at step 0 and holds its last value to the end
    (the paper's nAUC@1M with budget_steps = 10^6)."""
    pts = [(0, 0.0)] + [(r["env_step"], float(r[key])) for r in records if key in r and r["env_step"] <= budget_steps]
    pts.sort()
    area = 0.0
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        area += (x1 - x0) * (y0 + y1) / 2.0
    area += (budget_steps - pts[-1][0]) * pts[-1][1]
    return area / budget_steps
