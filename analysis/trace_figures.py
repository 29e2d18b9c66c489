#!/usr/bin/python3
"""Figures of closed-loop episodes from a per-step trace (`lidarad eval --trace FILE`):

    /usr/bin/python3 -m analysis.trace_figures TRACE.csv [--net NET.xml] [--traffic TRAFFIC.csv]
                     [--dest DIR] [--seeds S ...] [--cell 0.05] [--max-k 5]

writes, as PNG, PDF and SVG (text kept as text), into DIR (default: beside the trace):
  control_profiles   throttle/brake, steering (normalised commands, [-1, 1]) and speed (km/h)
                     against time (s, 0.1 s per env step), one line per episode
  trajectories       the ego's path in the world frame (m), coloured by speed, over the lanes of
                     NET (a SUMO net: `lidarad scenarios show FILE --seeds S` prints the one of a
                     seed; without --net the lanes are left out) and, with --traffic (the CSV
                     of `lidarad eval --trace-traffic`), the paths of the background vehicles
  compactness        residual-action compactness (below): the cells the absolute commands and
                     their residuals occupy, and the ratio against the chain length K
and prints the compactness table.

Residual-action compactness (the paper's Fig. 1 statistic, as computed here; the paper does not
give its cell size or chain length): the command space [-1, 1]^2 is cut into cells of `--cell`
(default 0.05, 40 per axis). A K-step absolute chain is (a_{t+1}, ..., a_{t+K}) in [-1, 1]^{2K}, the
K-step residual chain (a_{t+1} - a_t, ..., a_{t+K} - a_{t+K-1}); each is quantised per component
with the same cell size and the distinct cells are counted over all windows of all episodes. The
ratio absolute / residual is how many times fewer cells the residual chains occupy. Both counts
are bounded by the number of windows, so at large K (sparse data) the ratio falls towards 1: read it
with the window count beside it.
"""
import argparse
import csv
import sys
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

matplotlib.rcParams["svg.fonttype"] = "none"
FORMATS = ("png", "pdf", "svg")
STEP_S = 0.1  # env step, s
SUMO_TOOLS = "/usr/share/sumo/tools"  # sumolib (Debian's sumo-tools)
REQUIRED = ("seed", "step", "x_m", "y_m", "speed_kmh", "acc", "steer")


class TraceError(ValueError):
    """A trace file that is not what `lidarad eval --trace` writes (the message names file:line)."""


def csv_rows(path, required: Sequence[str], what: str, flag: str):
    """Yields (line number, row dict) of a CSV file written by `lidarad eval FLAG`, after checking that
    it opens and has the required columns; `what` names the file in the errors ("trace")."""
    path = Path(path)
    try:
        f = path.open(newline="")
    except OSError as e:
        raise TraceError(f"{path}: cannot read the {what} ({e.strerror})") from None
    with f:
        reader = csv.DictReader(f)
        missing = [c for c in required if c not in (reader.fieldnames or [])]
        if missing:
            raise TraceError(f"{path}:1: not a lidarad eval {flag} file: no column(s) {', '.join(missing)}")
        for row in reader:
            yield reader.line_num, row


def read_trace(path) -> Dict[int, Dict[str, np.ndarray]]:
    """The trace's episodes by seed: each a dict of columns (step, x_m, y_m, speed_kmh, acc, steer,
    ...) as float arrays in step order."""
    rows: Dict[int, List[dict]] = {}
    for line, row in csv_rows(path, REQUIRED, "trace", "--trace"):
        try:
            seed = int(row["seed"])
            rows.setdefault(seed, []).append({k: float(row[k]) for k in REQUIRED if k != "seed"})
        except (TypeError, ValueError):
            raise TraceError(f"{path}:{line}: expected numbers in {', '.join(REQUIRED)}") from None
    if not rows:
        raise TraceError(f"{path}: the trace holds no steps")
    out = {}
    for seed, steps in rows.items():
        steps.sort(key=lambda r: r["step"])
        out[seed] = {k: np.array([r[k] for r in steps]) for k in steps[0]}
    return out


def chain_cells(commands: Sequence[np.ndarray], k: int, cell: float, residual: bool) -> (int, int):
    """(distinct cells, windows) of the K-step chains of every episode's [T, 2] commands."""
    cells, windows = set(), 0
    for a in commands:
        if residual:
            seq = np.diff(a, axis=0)  # [T-1, 2]: a_{t+1} - a_t
        else:
            seq = a[1:]  # the same steps, absolute
        for t in range(len(seq) - k + 1):
            cells.add(tuple(np.floor(seq[t:t + k].reshape(-1) / cell).astype(int)))
            windows += 1
    return len(cells), windows


def compactness(episodes: Dict[int, Dict[str, np.ndarray]], cell: float, max_k: int) -> List[dict]:
    commands = [np.stack([e["acc"], e["steer"]], axis=1) for e in episodes.values() if len(e["acc"]) >= 2]
    rows = []
    for k in range(1, max_k + 1):
        absolute, windows = chain_cells(commands, k, cell, residual=False)
        resid, _ = chain_cells(commands, k, cell, residual=True)
        if windows == 0:
            break
        rows.append({"K": k, "windows": windows, "absolute_cells": absolute, "residual_cells": resid,
                     "ratio": absolute / max(resid, 1)})
    return rows


def labelled_files(items: Sequence[str], what: str) -> Dict[str, str]:
    """{label: path} of command-line arguments LABEL=FILE (one per agent of a comparison figure)."""
    out = {}
    for item in items or []:
        label, sep, path = item.partition("=")
        if not sep or not label or not path:
            raise TraceError(f"'{item}': expected LABEL=FILE for {what} (e.g. dreamerv3=runs/figs/dv3.csv)")
        if label in out:
            raise TraceError(f"label '{label}' given twice for {what}")
        out[label] = path
    return out


def save(fig, dest: Path, name: str) -> List[Path]:
    dest.mkdir(parents=True, exist_ok=True)
    paths = []
    for fmt in FORMATS:
        p = dest / f"{name}.{fmt}"
        fig.savefig(p, dpi=120, bbox_inches="tight")
        paths.append(p)
    plt.close(fig)
    return paths


def control_profiles(episodes, dest: Path) -> List[Path]:
    fig, axes = plt.subplots(3, 1, figsize=(7, 6.5), sharex=True)
    for seed, e in sorted(episodes.items()):
        t = e["step"] * STEP_S
        axes[0].plot(t, e["acc"], lw=1, label=f"seed {seed}")
        axes[1].plot(t, e["steer"], lw=1)
        axes[2].plot(t, e["speed_kmh"], lw=1)
    axes[0].set_ylabel("throttle / brake")
    axes[1].set_ylabel("steering")
    axes[2].set_ylabel("speed (km/h)")
    axes[2].set_xlabel("time (s)")
    for ax in axes[:2]:
        ax.set_ylim(-1.05, 1.05)
    if len(episodes) <= 10:
        axes[0].legend(fontsize=7, ncol=min(len(episodes), 5))
    fig.suptitle("Control profiles")
    return save(fig, dest, "control_profiles")


def net_lanes(net_path) -> (Dict[str, np.ndarray], Dict[str, float]):
    """Every lane of a SUMO net (junction lanes included) by id, read with sumolib: its shape as an
    [N, 2] array (m) and its width (m)."""
    if SUMO_TOOLS not in sys.path:
        sys.path.append(SUMO_TOOLS)
    try:
        import sumolib  # noqa: E402  (Debian's sumo-tools)
    except ImportError:
        raise TraceError(f"reading a net needs sumolib ({SUMO_TOOLS}, package sumo-tools)") from None
    if not Path(net_path).is_file():
        raise TraceError(f"{net_path}: no such net file")
    net = sumolib.net.readNet(str(net_path), withInternal=True)
    every = [lane for edge in net.getEdges(withInternal=True) for lane in edge.getLanes()]
    return ({lane.getID(): np.array(lane.getShape()) for lane in every},
            {lane.getID(): float(lane.getWidth()) for lane in every})


def lanes(net_path: Optional[str]):
    """Every lane's shape of a SUMO net as [N, 2] arrays (m); none without a net."""
    return list(net_lanes(net_path)[0].values()) if net_path else []


def read_traffic(path, seeds) -> Dict[tuple, np.ndarray]:
    """The background vehicles' paths of a `lidarad eval --trace-traffic` CSV, by (seed, vehicle):
    [N, 2] world positions (m) in step order, for the episodes in `seeds`."""
    paths: Dict[tuple, list] = {}
    for line, row in csv_rows(path, ("seed", "step", "vehicle", "x_m", "y_m"), "traffic trace", "--trace-traffic"):
        try:
            key = (int(row["seed"]), int(row["vehicle"]))
            paths.setdefault(key, []).append((int(row["step"]), float(row["x_m"]), float(row["y_m"])))
        except (TypeError, ValueError):
            raise TraceError(f"{path}:{line}: expected numbers in seed, step, vehicle, x_m, y_m") from None
    return {k: np.array([(x, y) for _, x, y in sorted(v)]) for k, v in paths.items() if k[0] in seeds}


def trajectories(episodes, dest: Path, net_path: Optional[str], traffic=None) -> List[Path]:
    fig, ax = plt.subplots(figsize=(7, 6))
    for shape in lanes(net_path):
        ax.plot(shape[:, 0], shape[:, 1], color="0.8", lw=3, solid_capstyle="round", zorder=1)
    for i, p in enumerate((traffic or {}).values()):
        ax.plot(p[:, 0], p[:, 1], color="tab:red", lw=0.6, alpha=0.5, zorder=2, label="traffic" if i == 0 else None)
        ax.plot(p[-1, 0], p[-1, 1], "s", color="tab:red", ms=2, alpha=0.6, zorder=2)
    if traffic:
        ax.legend(fontsize=7, loc="upper right")
    vmax = max(float(e["speed_kmh"].max()) for e in episodes.values()) or 1.0
    sc = None
    for seed, e in sorted(episodes.items()):
        ax.plot(e["x_m"], e["y_m"], color="0.4", lw=0.5, zorder=2)
        sc = ax.scatter(e["x_m"], e["y_m"], c=e["speed_kmh"], s=4, cmap="viridis", vmin=0, vmax=vmax, zorder=3)
        ax.annotate(str(seed), (e["x_m"][-1], e["y_m"][-1]), fontsize=6)
    fig.colorbar(sc, ax=ax, label="speed (km/h)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Closed-loop trajectories (bird's-eye view)")
    return save(fig, dest, "trajectories")


def compactness_figure(episodes, rows, cell: float, dest: Path, name: str = "compactness",
                       suptitle: Optional[str] = None) -> List[Path]:
    """The compactness figure, written as DEST/NAME.{png,pdf,svg}; `suptitle` above the panels."""
    commands = np.concatenate([np.stack([e["acc"], e["steer"]], axis=1) for e in episodes.values()])
    resid = np.concatenate([np.diff(np.stack([e["acc"], e["steer"]], axis=1), axis=0) for e in episodes.values()])
    edges = np.arange(-2.0, 2.0 + cell / 2, cell)
    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    for ax, data, title, lim in ((axes[0], commands, "absolute $a_t$", 1.05), (axes[1], resid, "residual $a_t - a_{t-1}$", 2.05)):
        h, _, _ = np.histogram2d(data[:, 0], data[:, 1], bins=[edges, edges])
        shown = np.ma.masked_equal(np.log1p(h.T), 0.0)  # empty cells stay white
        ax.imshow(shown, origin="lower", extent=[edges[0], edges[-1], edges[0], edges[-1]], cmap="magma_r")
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_xlabel("throttle / brake")
        ax.set_ylabel("steering")
        ax.set_title(f"{title}: {int((h > 0).sum())} cells")
    axes[2].plot([r["K"] for r in rows], [r["ratio"] for r in rows], "o-")
    axes[2].set_xlabel("chain length K (steps)")
    axes[2].set_ylabel("absolute / residual cells")
    axes[2].set_title(f"compactness (cell {cell:g})")
    if suptitle:
        fig.suptitle(suptitle)
    fig.tight_layout()
    return save(fig, dest, name)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m analysis.trace_figures", description=__doc__.split("\n\n")[0])
    ap.add_argument("trace", help="per-step trace CSV of lidarad eval --trace")
    ap.add_argument("--net", help="SUMO net whose lanes are drawn under the trajectories")
    ap.add_argument("--traffic", help="background vehicles of lidarad eval --trace-traffic, drawn under the trajectories")
    ap.add_argument("--dest", help="folder for the figures (default: the trace's folder)")
    ap.add_argument("--seeds", type=int, nargs="+", help="episodes to draw (default: all)")
    ap.add_argument("--cell", type=float, default=0.05, help="cell size of the compactness grid, command units (default 0.05)")
    ap.add_argument("--max-k", type=int, default=5, help="longest chain of the compactness table (default 5)")
    a = ap.parse_args(argv)
    if not a.cell > 0 or a.max_k < 1:
        print("analysis.trace_figures: --cell must be > 0 and --max-k >= 1", file=sys.stderr)
        return 2
    try:
        episodes = read_trace(a.trace)
        if a.seeds:
            unknown = sorted(set(a.seeds) - set(episodes))
            if unknown:
                raise TraceError(f"{a.trace}: no episode of seed(s) {', '.join(map(str, unknown))}")
            episodes = {s: episodes[s] for s in a.seeds}
        dest = Path(a.dest) if a.dest else Path(a.trace).resolve().parent
        rows = compactness(episodes, a.cell, a.max_k)
        traffic = read_traffic(a.traffic, set(episodes)) if a.traffic else None
        written = control_profiles(episodes, dest) + trajectories(episodes, dest, a.net, traffic)
        written += compactness_figure(episodes, rows, a.cell, dest)
    except TraceError as err:
        print(f"analysis.trace_figures: {err}", file=sys.stderr)
        return 2
    print("| K | windows | absolute cells | residual cells | ratio |")
    print("|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['K']} | {r['windows']} | {r['absolute_cells']} | {r['residual_cells']} | {r['ratio']:.1f} |")
    for p in written:
        print(f"analysis.trace_figures: wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
