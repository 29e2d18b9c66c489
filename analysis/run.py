"""Runs an experiment file: every (method, scenario, seed) is trained with `lidarad train`, then
tested with `lidarad eval` at each test density; a local pool, an MPI job or a Slurm array shares
the runs out.

    /usr/bin/python3 -m analysis.run EXPERIMENT.yaml [--budget NAME] [--jobs N] [--out DIR]
                                     [--lidarad PATH] [--device cpu|cuda] [--shard I/N] [--dry-run]

    mpirun -np N /usr/bin/python3 -m analysis.run EXPERIMENT.yaml ...   each rank takes its share
    sbatch --array=0-(N-1) analysis/slurm/experiment.sbatch EXPERIMENT.yaml   (see that file)

A training is shared by every experiment that trains the same thing: it lives under
OUT/_train/<scenario>/<agent>_<key>_s<seed>/, where <key> is a hash of the agent, its resolved
option file, the scenario, the training density and the budget's steps and evaluation settings.
So Table II, Table IV and the training curves train each (method, scenario, seed) once, as the
paper does (train at 0.20, test at each density). The evaluations of an experiment live under
OUT/<experiment>/<budget>/<scenario>/<method>_s<seed>/test_d<density>/. A run whose tests all hold
a summary.json is skipped; a training with a checkpoint is resumed (`--resume`); an evaluation
without its summary.json is done again. A training is locked (flock on <train dir>.lock) while it
runs, so two processes that need it train it once. One run's failure is reported (with its log)
and the others go on; the exit status is 1 when any failed. libsumo is one per process, so runs are
separate `lidarad` processes.
"""
import argparse
import fcntl
import hashlib
import json
import os
import shutil
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional

import yaml

from analysis import experiment as exp_mod
from analysis.rundir import latest_checkpoint_step, summary

REPO = exp_mod.REPO


def density_tag(d: Optional[float]) -> str:
    return "scenario" if d is None else f"{d:g}"


@dataclass(frozen=True)
class Run:
    """One (method, scenario, seed) of an experiment at a budget, and where it lives."""
    method: exp_mod.Method
    scenario: str            # scenario file
    seed: int
    budget: exp_mod.Budget
    train_density: Optional[float]
    test_densities: tuple
    dir: Path                # the experiment's folder of this run: its evaluations test_d*/
    train_dir: Optional[Path] = None  # the (shared) training run; None for idm-mobil

    @property
    def scenario_name(self) -> str:
        return Path(self.scenario).stem

    def test_dir(self, d: Optional[float]) -> Path:
        return self.dir / f"test_d{density_tag(d)}"

    def test_summary(self, d: Optional[float]) -> Optional[dict]:
        """summary.json of the evaluation at test density d, or None when it is missing or was made
        from another training than this run's (its config.yaml names the checkpoint it evaluated:
        a recipe that changed since gives a new training, and its old tests no longer count)."""
        t = self.test_dir(d)
        s = summary(t)
        if s is None or self.train_dir is None:
            return s
        cfg = t / "config.yaml"
        evaluated = (yaml.safe_load(cfg.read_text()) or {}).get("checkpoint") if cfg.is_file() else None
        if evaluated is None or Path(evaluated).resolve() != self.train_dir.resolve():
            return None
        return s

    def done(self) -> bool:
        return all(self.test_summary(d) is not None for d in self.test_densities)


def resolved_agent_options(m: exp_mod.Method) -> Optional[dict]:
    """The method's recipe file with its `set:` overrides applied, or None for built-in defaults."""
    if not m.config and not m.overrides:
        return None
    base = (yaml.safe_load((REPO / m.config).read_text()) if m.config else {}) or {}
    for dotted, value in m.overrides.items():
        node = base
        parts = dotted.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = value
    return base


def train_key(m: exp_mod.Method, scenario: str, train_density: Optional[float], budget: exp_mod.Budget) -> str:
    """What makes two trainings the same (the seed aside): 10 hex digits of a SHA-1."""
    what = {"agent": m.agent, "options": resolved_agent_options(m), "scenario": scenario,
            "train_density": train_density, "steps": budget.steps, "eval_every": budget.eval_every,
            "eval_episodes": budget.eval_episodes}
    return hashlib.sha1(json.dumps(what, sort_keys=True).encode()).hexdigest()[:10]


def plan(e: exp_mod.Experiment, budget: exp_mod.Budget, out: Path) -> List[Run]:
    """Every run of the experiment, in a fixed order (scenario, method, seed)."""
    runs = []
    for sc in e.scenarios:
        for m in e.methods:
            key = train_key(m, sc, e.train_density, budget) if m.learned else None
            for s in e.seeds_of(budget):
                d = out / e.name / budget.name / Path(sc).stem / f"{m.label}_s{s}"
                t = out / "_train" / Path(sc).stem / f"{m.agent}_{key}_s{s}" if m.learned else None
                runs.append(Run(m, sc, s, budget, e.train_density, tuple(e.test_densities), d, t))
    return runs


def shard_of(args_shard: Optional[str]):
    """(index, count) of this process: --shard I/N, else an MPI rank (Open MPI, MPICH/PMI), else (0, 1)."""
    if args_shard:
        i, n = (int(x) for x in args_shard.split("/"))
        if not 0 <= i < n:
            raise SystemExit(f"analysis.run: --shard {args_shard}: expected I/N with 0 <= I < N")
        return i, n
    for rank, size in [("OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE"), ("PMI_RANK", "PMI_SIZE"),
                       ("SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT")]:
        if rank in os.environ and size in os.environ:
            return int(os.environ[rank]), int(os.environ[size])
    return 0, 1


def agent_config_file(run: Run) -> Optional[str]:
    """The recipe file of the run's method, with its `set:` overrides applied (written beside the training)."""
    m = run.method
    if not m.overrides:
        return str(REPO / m.config) if m.config else None
    path = run.train_dir.parent / f"{run.train_dir.name}.agent.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".tmp{os.getpid()}")
    tmp.write_text(yaml.safe_dump(resolved_agent_options(m), sort_keys=True))
    os.replace(tmp, path)
    return str(path)


def train_commands(run: Run, lidarad: str, device: str) -> List[tuple]:
    """The (command, log file, folder to clear first) steps still to do for the run's training."""
    if not run.method.learned:
        return []
    b = run.budget
    step = latest_checkpoint_step(run.train_dir)
    if step >= b.steps:
        return []  # trained
    if step > 0:
        return [([lidarad, "--threads", "1", "train", "--resume", str(run.train_dir), "--steps", str(b.steps)],
                 run.train_dir.with_suffix(".log"), None)]
    cmd = [lidarad, "--threads", "1", "train", "--agent", run.method.agent, "--scenario", run.scenario,
           "--seed", str(run.seed), "--steps", str(b.steps), "--eval-every", str(b.eval_every),
           "--eval-episodes", str(b.eval_episodes), "--checkpoint-every", str(max(1, min(b.steps, 10000))),
           "--device", device, "--out", str(run.train_dir)]
    if run.train_density is not None:
        cmd += ["--density", str(run.train_density)]
    cfg = agent_config_file(run)
    if cfg:
        cmd += ["--config", cfg]
    return [(cmd, run.train_dir.with_suffix(".log"), run.train_dir)]  # a run without a checkpoint starts over


def test_commands(run: Run, lidarad: str) -> List[tuple]:
    """The evaluation steps still to do for `run`, one per test density without its summary.json."""
    steps = []
    for d in run.test_densities:
        t = run.test_dir(d)
        if run.test_summary(d) is not None:
            continue
        cmd = [lidarad, "--threads", "1", "eval", "--scenario", run.scenario, "--episodes", str(run.budget.test_episodes),
               "--out", str(t)]
        cmd += ["--checkpoint", str(run.train_dir)] if run.method.learned else ["--policy", "idm-mobil"]
        if d is not None:
            cmd += ["--density", str(d)]
        steps.append((cmd, t.with_suffix(".log"), t))
    return steps


def commands(run: Run, lidarad: str, device: str) -> List[tuple]:
    """The (command, log file, folder to clear first) steps still to do for `run`, in order."""
    return train_commands(run, lidarad, device) + test_commands(run, lidarad)


def format_eta(seconds: Optional[float]) -> str:
    if seconds is None:
        return "--:--:--"
    s = int(seconds)
    return f"{s // 3600:02d}:{s // 60 % 60:02d}:{s % 60:02d}"


class Progress:
    """Counts runs done, running and failed, and prints one line per change with an ETA. A run's
    duration is estimated by the mean of the finished runs of its method (runs of one method at one
    budget take alike; methods differ by 10x and more, e.g. SAC inside its warm-up against a world
    model), else by the mean of all finished runs; the runs not finished are shared out over the
    workers."""

    def __init__(self, todo: List[Run], total: int, workers: int, quiet: bool):
        self.total, self.workers, self.quiet = total, workers, quiet
        self.done, self.running, self.failed = total - len(todo), 0, 0
        self.pending = [r.method.label for r in todo]  # the methods of the runs not finished, in order
        self.durations: Dict[str, List[float]] = {}
        self.lock = threading.Lock()

    def eta(self) -> Optional[float]:
        if not self.pending:
            return 0.0
        finished = [d for ds in self.durations.values() for d in ds]
        if not finished:
            return None
        overall = sum(finished) / len(finished)
        left = sum(sum(self.durations[m]) / len(self.durations[m]) if m in self.durations else overall
                   for m in self.pending)
        return left / max(1, min(self.workers, len(self.pending)))

    def line(self):
        if not self.quiet:
            print(f"[experiment] runs {self.done}/{self.total} done, {self.running} running, {self.failed} failed"
                  f"  ETA {format_eta(self.eta())}", flush=True)

    def start(self):
        with self.lock:
            self.running += 1
            self.line()

    def end(self, run: Run, ok: bool, seconds: float):
        with self.lock:
            self.running -= 1
            self.pending.remove(run.method.label)
            if ok:
                self.done += 1
                self.durations.setdefault(run.method.label, []).append(seconds)
            else:
                self.failed += 1
            self.line()


def execute(run: Run, lidarad: str, device: str, progress: Progress) -> Optional[str]:
    """Does what is left of `run`; returns None or the failure's description."""
    progress.start()
    t0 = time.time()

    def call(steps) -> Optional[str]:
        for cmd, log, clear in steps:
            if clear is not None and clear.exists():
                shutil.rmtree(clear)
            log.parent.mkdir(parents=True, exist_ok=True)
            with open(log, "a") as f:
                f.write("$ " + " ".join(cmd) + "\n")
                f.flush()
                rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=REPO)
            if rc != 0:
                return f"{run.dir}: exit status {rc} of `{' '.join(cmd[3:5])} ...` (log: {log})"
        return None

    error = None
    if run.method.learned:
        # one process trains a shared training; the others wait here, then find it trained
        run.train_dir.parent.mkdir(parents=True, exist_ok=True)
        with open(run.train_dir.with_suffix(".lock"), "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            error = call(train_commands(run, lidarad, device))
    if error is None:
        error = call(test_commands(run, lidarad))
    progress.end(run, error is None, time.time() - t0)
    return error


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m analysis.run", description=__doc__.split("\n\n")[0])
    ap.add_argument("experiment", help="experiment file (analysis/experiments/*.yaml)")
    ap.add_argument("--budget", help="budget name of the file (default: its default_budget)")
    ap.add_argument("--jobs", type=int, default=max(1, (os.cpu_count() or 2)), help="runs side by side in this process (default: the cores)")
    ap.add_argument("--out", default=str(REPO / "runs" / "experiments"), help="root of the run folders (default runs/experiments)")
    ap.add_argument("--lidarad", default=os.environ.get("LIDARAD", str(REPO / "build" / "apps" / "lidarad")),
                    help="the lidarad program (default $LIDARAD or build/apps/lidarad)")
    ap.add_argument("--device", default="cpu", help="passed to `lidarad train --device` (cpu, cuda, cuda:N)")
    ap.add_argument("--shard", help="I/N: do only the runs i with i %% N == I (default: the MPI rank and size, if any)")
    ap.add_argument("--dry-run", action="store_true", help="print what would run and stop")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    a = ap.parse_args(argv)
    if a.jobs < 1:
        ap.error(f"--jobs must be >= 1, got {a.jobs}")
    loaded = exp_mod.load_for_command(a.experiment, a.budget)
    if loaded is None:
        return 2
    e, budget = loaded
    if not a.dry_run and not os.access(a.lidarad, os.X_OK):
        print(f"error: {a.lidarad}: the lidarad program is not there (build it, or give --lidarad)", file=sys.stderr)
        return 2
    index, count = shard_of(a.shard)
    runs = [r for i, r in enumerate(plan(e, budget, Path(a.out))) if i % count == index]
    todo = [r for r in runs if not r.done()]
    if a.dry_run:
        for r in runs:
            steps = commands(r, a.lidarad, a.device)
            print(f"{r.dir}: " + ("done" if not steps else " && ".join(" ".join(c[0][3:5]) for c in steps)))
        return 0
    if not a.quiet:
        print(f"[experiment] {e.name} at budget {budget.name} ({budget.steps} env steps): {len(runs)} runs"
              + (f" (shard {index}/{count})" if count > 1 else "") + f", {len(runs) - len(todo)} already done, "
              f"{min(a.jobs, max(1, len(todo)))} side by side", flush=True)
    progress = Progress(todo, len(runs), a.jobs, a.quiet)
    with ThreadPoolExecutor(max_workers=a.jobs) as pool:
        errors = [x for x in pool.map(lambda r: execute(r, a.lidarad, a.device, progress), todo) if x]
    for x in errors:
        print(f"error: run failed: {x}", file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
