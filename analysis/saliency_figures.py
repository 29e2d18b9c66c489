#!/usr/bin/python3
"""Policy saliency on a bird's-eye view (the paper's policy-saliency figure), from the saliency
traces of `lidarad eval --trace-saliency FILE`:

    /usr/bin/python3 -m analysis.saliency_figures LABEL=SALIENCY.csv [LABEL=SALIENCY.csv ...]
        [--seed S] [--steps T ...] [--net NET.xml] [--traffic LABEL=TRAFFIC.csv ...] [--dest DIR]

A saliency trace has one row per decision: seed, step (0 = the reset observation), the ego pose
(x_m, y_m in the world frame, heading_rad CCW from +x), speed_kmh, the mode action [acc, steer]
the policy chose, the observation obs0..obs258 it read, and sal0..sal258: the saliency of each
observation entry, |d a / d o_i| = the Euclidean norm over the two action components of the
gradient of the policy's mode action with respect to that entry (raw observation units; for a
world model through the straight-through posterior and its recurrent state held fixed).

Writes (PNG, PDF, SVG) into DIR (default: beside the first file):
  saliency_bev      one row of panels per policy, one column per step: the lanes of NET around
                    the ego, the background vehicles at that step (--traffic), the ego, and its 240
                    LiDAR beams drawn to their hit distance, coloured by the beam's saliency
                    (normalised per panel; warmer = the action depends more on that reading); the
                    panel's title gives the saliency shares of the ego state (obs 0-8), the
                    navigation (9-18) and the LiDAR (19-258)
  saliency_beams    the mean LiDAR saliency against the beam's angle (0 = ahead, CCW), per policy
and prints, per policy, the group shares and the concentration of the LiDAR saliency: its
normalised entropy over the 240 beams (1 = spread evenly, 0 = one beam) and the share on the
beams within 30 degrees of straight ahead.
"""
import argparse
import csv
import json
import sys
from pathlib import Path
from typing import Dict, List, Optional

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

from analysis.trace_figures import FORMATS, TraceError, labelled_files, lanes, save  # noqa: E402

matplotlib.rcParams["svg.fonttype"] = "none"

OBS_DIM = 259
LIDAR_FIRST, LIDAR_BEAMS, LIDAR_RANGE_M = 19, 240, 50.0  # docs/task.md, observation table
GROUPS = {"ego": slice(0, 9), "navigation": slice(9, 19), "lidar": slice(19, 259)}
EGO_LENGTH_M, EGO_WIDTH_M = 4.515, 1.852  # drawn size of the ego, m (cosim/ego_vehicle.h, EgoVehicleParams)
VIEW_HALF_M = LIDAR_RANGE_M + 5.0  # half width of a panel's view around the ego, m: the whole scan
AHEAD_DEG = 30.0
CMAP = "plasma_r"  # light (low saliency) to dark purple (high): faint beams stay visible on white


class SaliencyError(ValueError):
    """A saliency trace that is not what `lidarad eval --trace-saliency` writes (names file:line)."""


def read_saliency(path) -> Dict[int, Dict[str, np.ndarray]]:
    """The trace's episodes by seed: step [T], pose [T, 3], speed [T], action [T, 2], obs [T, 259],
    sal [T, 259], in step order."""
    path = Path(path)
    try:
        f = path.open(newline="")
    except OSError as e:
        raise SaliencyError(f"{path}: cannot read the saliency trace ({e.strerror})") from None
    head = ["seed", "step", "x_m", "y_m", "heading_rad", "speed_kmh", "acc", "steer"]
    expected = head + [f"obs{i}" for i in range(OBS_DIM)] + [f"sal{i}" for i in range(OBS_DIM)]
    rows: Dict[int, list] = {}
    with f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header != expected:
            raise SaliencyError(f"{path}:1: not a lidarad eval --trace-saliency file (expected columns "
                                f"{','.join(head)},obs0..obs258,sal0..sal258)")
        for row in reader:
            if len(row) != len(expected):
                raise SaliencyError(f"{path}:{reader.line_num}: expected {len(expected)} values, got {len(row)}")
            try:
                rows.setdefault(int(row[0]), []).append([float(v) for v in row[1:]])
            except ValueError:
                raise SaliencyError(f"{path}:{reader.line_num}: expected numbers") from None
    if not rows:
        raise SaliencyError(f"{path}: the trace holds no steps")
    out = {}
    for seed, r in rows.items():
        a = np.array(sorted(r, key=lambda v: v[0]))
        out[seed] = {"step": a[:, 0].astype(int), "pose": a[:, 1:4], "speed": a[:, 4], "action": a[:, 5:7],
                     "obs": a[:, 7:7 + OBS_DIM], "sal": a[:, 7 + OBS_DIM:]}
    return out


def group_shares(sal: np.ndarray) -> Dict[str, float]:
    """Shares of the total saliency of each observation group, over the rows of [T, 259] `sal`."""
    total = float(sal.sum()) or 1.0
    return {g: float(sal[:, s].sum()) / total for g, s in GROUPS.items()}


def beam_angles() -> np.ndarray:
    """Each beam's angle from the heading, rad (beam 0 ahead, counter-clockwise)."""
    return 2.0 * np.pi * np.arange(LIDAR_BEAMS) / LIDAR_BEAMS


def concentration(sal: np.ndarray) -> Dict[str, float]:
    """Normalised entropy of the mean LiDAR saliency over the beams and its share ahead."""
    beams = sal[:, LIDAR_FIRST:].mean(axis=0)
    total = float(beams.sum())
    if total <= 0:
        return {"entropy": float("nan"), "share_ahead": float("nan")}
    p = beams / total
    nz = p[p > 0]
    ang = np.degrees(beam_angles())
    ahead = (ang <= AHEAD_DEG) | (ang >= 360.0 - AHEAD_DEG)
    return {"entropy": float(-(nz * np.log(nz)).sum() / np.log(LIDAR_BEAMS)), "share_ahead": float(p[ahead].sum())}


def read_traffic_boxes(path, seed: int) -> Dict[int, np.ndarray]:
    """Background vehicles by step of a `--trace-traffic` CSV: [n, 5] (x, y, heading, length, width)."""
    path = Path(path)
    try:
        f = path.open(newline="")
    except OSError as e:
        raise SaliencyError(f"{path}: cannot read the traffic trace ({e.strerror})") from None
    cols = ("seed", "step", "x_m", "y_m", "heading_rad", "length_m", "width_m")
    by_step: Dict[int, list] = {}
    with f:
        reader = csv.DictReader(f)
        missing = [c for c in cols if c not in (reader.fieldnames or [])]
        if missing:
            raise SaliencyError(f"{path}:1: not a lidarad eval --trace-traffic file: no column(s) {', '.join(missing)}")
        for row in reader:
            try:
                if int(row["seed"]) != seed:
                    continue
                by_step.setdefault(int(row["step"]), []).append([float(row[c]) for c in cols[2:]])
            except ValueError:
                raise SaliencyError(f"{path}:{reader.line_num}: expected numbers") from None
    return {k: np.array(v) for k, v in by_step.items()}


def box(x, y, heading, length, width) -> np.ndarray:
    c, s = np.cos(heading), np.sin(heading)
    corners = np.array([[length / 2, width / 2], [-length / 2, width / 2], [-length / 2, -width / 2],
                        [length / 2, -width / 2]])
    return corners @ np.array([[c, s], [-s, c]]) + np.array([x, y])


def panel(ax, ep, i: int, lane_shapes, traffic_boxes: Optional[np.ndarray]):
    x, y, h = ep["pose"][i]
    for shape in lane_shapes:
        ax.plot(shape[:, 0], shape[:, 1], color="0.8", lw=3, solid_capstyle="round", zorder=1)
    for v in (traffic_boxes if traffic_boxes is not None else []):
        ax.add_patch(Polygon(box(*v), closed=True, fc="tab:blue", ec="k", lw=0.4, zorder=3))
    reading = ep["obs"][i, LIDAR_FIRST:]
    sal = ep["sal"][i, LIDAR_FIRST:]
    norm = sal / (sal.max() or 1.0)
    ang = h + beam_angles()
    ends = np.stack([x + reading * LIDAR_RANGE_M * np.cos(ang), y + reading * LIDAR_RANGE_M * np.sin(ang)], axis=1)
    segs = np.stack([np.broadcast_to([x, y], ends.shape), ends], axis=1)
    order = np.argsort(norm)  # the most salient beams drawn last, on top
    # every beam faint, so that the scan's shape shows; warmer, wider and more opaque with saliency
    colours = plt.get_cmap(CMAP)(norm[order])
    colours[:, 3] = 0.12 + 0.88 * norm[order]
    lc = LineCollection(segs[order], colors=colours, linewidths=0.4 + 2.2 * norm[order], zorder=2)
    ax.add_collection(lc)
    hit = reading < 1.0
    ax.scatter(ends[hit, 0], ends[hit, 1], s=3, color="0.3", zorder=2.5)
    ax.add_patch(Polygon(box(x, y, h, EGO_LENGTH_M, EGO_WIDTH_M), closed=True, fc="tab:red", ec="k", lw=0.6, zorder=4))
    ax.set_xlim(x - VIEW_HALF_M, x + VIEW_HALF_M)
    ax.set_ylim(y - VIEW_HALF_M, y + VIEW_HALF_M)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=6)
    return plt.cm.ScalarMappable(norm=plt.Normalize(0, 1), cmap=CMAP)


def bev_figure(traces, seed, steps, net, traffic, dest: Path) -> List[Path]:
    lane_shapes = lanes(net)
    fig, axes = plt.subplots(len(traces), len(steps), figsize=(3.4 * len(steps) + 0.8, 3.6 * len(traces)),
                             squeeze=False)
    lc = None
    for r, (label, eps) in enumerate(traces.items()):
        ep = eps[seed]
        boxes = read_traffic_boxes(traffic[label], seed) if label in traffic else {}
        for c, t in enumerate(steps):
            idx = np.nonzero(ep["step"] == t)[0]
            ax = axes[r][c]
            if idx.size == 0:
                ax.set_axis_off()
                ax.set_title(f"{label}: episode ended before step {t}", fontsize=7)
                continue
            i = int(idx[0])
            lc = panel(ax, ep, i, lane_shapes, boxes.get(t))
            sh = group_shares(ep["sal"][i:i + 1])
            ax.set_title(f"{label}, step {t} ({ep['speed'][i]:.0f} km/h)\nego {100 * sh['ego']:.0f} % · nav "
                         f"{100 * sh['navigation']:.0f} % · LiDAR {100 * sh['lidar']:.0f} %", fontsize=7)
    if lc is not None:
        fig.colorbar(lc, ax=[a for row in axes for a in row], label="beam saliency (normalised per panel)", shrink=0.8)
    fig.suptitle(f"Policy saliency, seed {seed}", y=1.02)
    return save(fig, dest, "saliency_bev")


def beams_figure(traces, dest: Path) -> List[Path]:
    fig, ax = plt.subplots(figsize=(7, 3.5))
    deg = np.degrees(beam_angles())
    shown = np.where(deg > 180, deg - 360, deg)
    order = np.argsort(shown)
    for label, eps in traces.items():
        sal = np.concatenate([e["sal"] for e in eps.values()])
        beams = sal[:, LIDAR_FIRST:].mean(axis=0)
        ax.plot(shown[order], beams[order] / (beams.sum() or 1.0), lw=1.2, label=label)
    ax.set_xlabel("beam angle from the heading (deg, CCW; 0 = ahead)")
    ax.set_ylabel("share of the LiDAR saliency")
    ax.set_xlim(-180, 180)
    ax.legend(fontsize=8)
    ax.set_title("LiDAR saliency by beam (mean over all steps)")
    return save(fig, dest, "saliency_beams")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m analysis.saliency_figures", description=__doc__.split("\n\n")[0])
    ap.add_argument("saliency", nargs="+", metavar="LABEL=FILE", help="a saliency trace of lidarad eval --trace-saliency")
    ap.add_argument("--seed", type=int, help="the episode drawn (default: the first seed of the first file)")
    ap.add_argument("--steps", type=int, nargs="+", help="steps drawn (default: 3 spread over the first file's episode)")
    ap.add_argument("--net", help="SUMO net whose lanes are drawn (lidarad scenarios show FILE --seeds S prints it)")
    ap.add_argument("--traffic", nargs="+", metavar="LABEL=FILE", help="the --trace-traffic CSV of a policy's episodes")
    ap.add_argument("--dest", help="folder for the figures (default: beside the first file)")
    a = ap.parse_args(argv)
    try:
        files = labelled_files(a.saliency, "the saliency traces")
        traffic = labelled_files(a.traffic, "--traffic")
        unknown = sorted(set(traffic) - set(files))
        if unknown:
            raise SaliencyError(f"--traffic for unknown label(s) {', '.join(unknown)}")
        traces = {label: read_saliency(path) for label, path in files.items()}
        first = next(iter(traces.values()))
        seed = a.seed if a.seed is not None else min(first)
        for label, eps in traces.items():
            if seed not in eps:
                raise SaliencyError(f"{files[label]}: no episode of seed {seed}")
        ep = first[seed]
        steps = a.steps or sorted({int(ep["step"][int(round(f * (len(ep["step"]) - 1)))]) for f in (0.2, 0.5, 0.8)})
        dest = Path(a.dest) if a.dest else Path(next(iter(files.values()))).resolve().parent
        written = bev_figure(traces, seed, steps, a.net, traffic, dest) + beams_figure(traces, dest)
    except (SaliencyError, TraceError) as err:
        print(f"analysis.saliency_figures: {err}", file=sys.stderr)
        return 2
    summary = {}
    print("| policy | steps | ego % | navigation % | LiDAR % | LiDAR entropy | LiDAR share ±30° ahead |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for label, eps in traces.items():
        sal = np.concatenate([e["sal"] for e in eps.values()])
        sh, co = group_shares(sal), concentration(sal)
        summary[label] = {"file": files[label], "steps": int(sal.shape[0]), "shares": sh, **co}
        print(f"| {label} | {sal.shape[0]} | {100 * sh['ego']:.1f} | {100 * sh['navigation']:.1f} | "
              f"{100 * sh['lidar']:.1f} | {co['entropy']:.3f} | {co['share_ahead']:.3f} |")
    (dest / "saliency.json").write_text(json.dumps(summary, indent=2) + "\n")
    for p in written + [dest / "saliency.json"]:
        print(f"analysis.saliency_figures: wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
