"""A tiny trained world-model checkpoint and its diagnostic traces, shared by the tests of
analysis/latent_figures.py and analysis/saliency_figures.py: `lidarad train` for 60 env steps with
a tiny DreamerV3, then `lidarad eval` of 2 episodes with --trace-latent, --trace-saliency and
--trace-traffic."""
import os
import subprocess
from pathlib import Path

SOURCE_DIR = Path(os.environ.get("LIDARAD_SOURCE_DIR", Path(__file__).resolve().parents[2]))
LIDARAD_BIN = os.environ.get("LIDARAD_BIN", str(SOURCE_DIR / "build" / "apps" / "lidarad"))
TINY_DREAMER = ("size: tiny\ndeter: 32\nhidden: 16\nunits: 16\nstoch: 4\nclasses: 4\nblocks: 8\n"
                "batch: 4\nlength: 8\ntrain_ratio: 32\n")


def env():
    return dict(os.environ, SUMO_HOME=os.environ.get("SUMO_HOME", "/usr/share/sumo"))


def traced_run(d: Path, density: float = 0.2) -> dict:
    """Trains the tiny agent in d/run and writes its traces into d; returns their paths and the net."""
    scenario = str(SOURCE_DIR / "scenarios" / "straight.yaml")
    cfg = d / "dreamerv3.yaml"
    cfg.write_text(TINY_DREAMER)
    subprocess.run([LIDARAD_BIN, "train", "--agent", "dreamerv3", "--config", str(cfg), "--scenario", scenario,
                    "--density", "0", "--steps", "60", "--seed", "1", "--eval-every", "0", "--out", str(d / "run")],
                   check=True, env=env(), capture_output=True)
    paths = {k: d / f"{k}.csv" for k in ("latent", "saliency", "traffic")}
    subprocess.run([LIDARAD_BIN, "eval", "--checkpoint", str(d / "run"), "--scenario", scenario, "--density",
                    str(density), "--episodes", "2", "--trace-latent", str(paths["latent"]), "--trace-saliency",
                    str(paths["saliency"]), "--trace-traffic", str(paths["traffic"])],
                   check=True, env=env(), capture_output=True)
    shown = subprocess.run([LIDARAD_BIN, "scenarios", "show", scenario, "--seeds", "10000"], check=True, env=env(),
                           capture_output=True, text=True).stdout
    paths["net"] = next(line.split(" net ", 1)[1].strip() for line in shown.splitlines() if " net " in line)
    return paths
