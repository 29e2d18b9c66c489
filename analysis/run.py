"""Runs an experiment file: every (method, scenario, seed) is trained with `lidarad train`, then
tested with `lidarad eval` at each test density; a local pool, an MPI job or a Slurm array shares
the runs out.

    /usr/bin/python3 -m analysis.run EXPERIMENT.yaml [--budget NAME] [--jobs N] [--out DIR]
                                     [--lidarad PATH] [--device cpu|cuda] [--shard I/N] [--dry-run]

    mpirun -np N /usr/bin/python3 -m analysis.run EXPERIMENT.yaml ...   each rank takes its share
    sbatch --array=0-(N-1) analysis/slurm/experiment.sbatch EXPERIMENT.yaml   (see that file)

Runs live under OUT/<experiment>/<budget>/<scenario>/<method>_s<seed>/ (the train run) with
test_d<density>/ inside (the evaluations). A run whose tests all hold a summary.json is skipped;
a train run with a checkpoint is resumed (`--resume`); an evaluation without its summary.json is
done again. One run's failure is reported (with its log) and the others go on; the exit status is
1 when any failed. libsumo is one per process, so runs are separate `lidarad` processes.
"""
import argparse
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
    dir: Path                # the train run (or, for idm-mobil, the folder of its evaluations)

    @property
    def scenario_name(self) -> str:
        return Path(self.scenario).stem

    def test_dir(self, d: Optional[float]) -> Path:
        return self.dir / f"test_d{density_tag(d)}"

    def done(self) -> bool:
        return all(summary(self.test_dir(d)) is not None for d in self.test_densities)


def plan(e: exp_mod.Experiment, budget: exp_mod.Budget, out: Path) -> List[Run]:
    """Every run of the experiment, in a fixed order (scenario, method, seed)."""
    runs = []
    for sc in e.scenarios:
        for m in e.methods:
            for s in e.seeds_of(budget):
                d = out / e.name / budget.name / Path(sc).stem / f"{m.label}_s{s}"
                runs.append(Run(m, sc, s, budget, e.train_density, tuple(e.test_densities), d))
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
    """The recipe file of the run's method, with its `set:` overrides applied (written beside the run)."""
    m = run.method
    if not m.overrides:
        return str(REPO / m.config) if m.config else None
    base = yaml.safe_load((REPO / m.config).read_text()) if m.config else {}
    base = base or {}
    for dotted, value in m.overrides.items():
        node = base
        parts = dotted.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = value
    path = run.dir.parent / f"{m.label}.agent.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".tmp{os.getpid()}")
    tmp.write_text(yaml.safe_dump(base, sort_keys=True))
    os.replace(tmp, path)
    return str(path)


def commands(run: Run, lidarad: str, device: str) -> List[tuple]:
    """The (command, log file, folder to clear first) steps still to do for `run`, in order."""
    steps = []
    b = run.budget
    if run.method.learned:
        step = latest_checkpoint_step(run.dir)
        if step >= b.steps:
            pass  # trained
        elif step > 0:
            steps.append(([lidarad, "--threads", "1", "train", "--resume", str(run.dir), "--steps", str(b.steps)],
                          run.dir.with_suffix(".log"), None))
        else:
            cmd = [lidarad, "--threads", "1", "train", "--agent", run.method.agent, "--scenario", run.scenario,
                   "--seed", str(run.seed), "--steps", str(b.steps), "--eval-every", str(b.eval_every),
                   "--eval-episodes", str(b.eval_episodes), "--checkpoint-every", str(max(1, min(b.steps, 10000))),
                   "--device", device, "--out", str(run.dir)]
            if run.train_density is not None:
                cmd += ["--density", str(run.train_density)]
            cfg = agent_config_file(run)
            if cfg:
                cmd += ["--config", cfg]
            steps.append((cmd, run.dir.with_suffix(".log"), run.dir))  # a run without a checkpoint starts over
    for d in run.test_densities:
        t = run.test_dir(d)
        if summary(t) is not None:
            continue
        cmd = [lidarad, "--threads", "1", "eval", "--scenario", run.scenario, "--episodes", str(b.test_episodes),
               "--out", str(t)]
        cmd += ["--checkpoint", str(run.dir)] if run.method.learned else ["--policy", "idm-mobil"]
        if d is not None:
            cmd += ["--density", str(d)]
        steps.append((cmd, t.with_suffix(".log"), t))
    return steps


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
    error = None
    for cmd, log, clear in commands(run, lidarad, device):
        if clear is not None and clear.exists():
            shutil.rmtree(clear)
        log.parent.mkdir(parents=True, exist_ok=True)
        with open(log, "a") as f:
            f.write("$ " + " ".join(cmd) + "\n")
            f.flush()
            rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=REPO)
        if rc != 0:
            error = f"{run.dir}: exit status {rc} of `{' '.join(cmd[3:5])} ...` (log: {log})"
            break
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
