#!/usr/bin/python3
"""Where and how the episodes of a per-step trace (`lidarad eval --trace FILE`) end:

    /usr/bin/python3 -m analysis.episode_ends TRACE.csv --scenario SCENARIO.yaml [--lidarad BIN]
    /usr/bin/python3 -m analysis.episode_ends TRACE.csv --net SEED=NET.xml [--net SEED=NET.xml ...]
                     [--bound 0.98] [--max-residual 0.5]

prints, as Markdown:
  - one row per episode: its termination, route completion (%), the SUMO lane its last pose lies
    nearest to (a name starting with ':' is a junction lane) and how far (m), the speed at the end
    and the episode's peak speed (km/h), its peak heading error (degrees: the largest angle over its
    steps between the ego's heading and the direction of the lane piece nearest to it; a car that
    weaves across its lanes shows it even when it stays on the road) with the step it happens at and
    the route completion there (%: where along the route a swing peaks, e.g. after the route's
    switch to its last road), and, for an episode whose
    nearest lane is a ring lane of a roundabout (`O<k>_ring…` or its junction lanes `:O<k>_ring…`,
    the procedural maps' ring pieces), whether its last pose lies inside the ring's surface, on it
    or outside it, and its radial offset from the surface's middle (m, positive outwards; the
    surface is the ring's lanes with their widths);
  - the terminations by the road they happen on (the lane name without its lane index);
  - the commands' time at their bound: the share of all steps with throttle >= BOUND, throttle
    <= -BOUND and |steer| >= BOUND. LIDAR-AD's actions are bounded by |a| <= 1 - eps (eps of
    `lidar_ad.rawm`), so BOUND = 1 - eps - 0.001 counts the steps at its bound; the default 0.979
    is that of eps 0.02 and also counts DreamerV3's and SAC's saturated commands (|a| <= 1).
  - the share of steps that brake (acc < 0) and the median speed over all steps (km/h);
  - the median and the largest of the episodes' peak heading errors (degrees);
  - with --max-residual DELTA (LIDAR-AD's `rawm.max_residual`) and a trace whose du columns are
    not all 0: the share of all steps with du_acc >= 0.98 DELTA (the throttle residual pinned at
    its bound) and, of the steps with the throttle at its bound, the share with du_acc >= 0.9 DELTA
    (the head still pushing outwards where the clamp lets nothing through: wind-up).

With --scenario the nets are the ones `lidarad scenarios show SCENARIO --seeds ...` names (they are
built and cached on the way); --net gives them by hand.
"""
import argparse
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from analysis.trace_figures import TraceError, csv_rows  # noqa: E402
from analysis.trace_figures import net_lanes as read_lanes  # noqa: E402  (shapes and widths by lane id)

REQUIRED = ("seed", "step", "x_m", "y_m", "heading_rad", "speed_kmh", "acc", "steer", "route_completion",
            "termination")
RING = re.compile(r"^:?O\d+_ring")


class EndsError(TraceError):
    """Bad input (the message names the file, and the line where there is one)."""


def read_trace(path) -> Dict[int, dict]:
    """Per seed: the steps' number, x, y (m), heading (rad), speed (km/h), acc, steer, route completion
    (fraction) and du_acc (0 where the trace has no du columns) as arrays in step order, and the last
    step's route completion and termination."""
    rows: Dict[int, list] = {}
    for line, row in csv_rows(path, REQUIRED, "trace", "--trace"):
        try:
            rows.setdefault(int(row["seed"]), []).append(
                (float(row["step"]), float(row["x_m"]), float(row["y_m"]), float(row["speed_kmh"]),
                 float(row["acc"]), float(row["steer"]), float(row["route_completion"]), row["termination"],
                 float(row["du_acc"]) if row.get("du_acc") not in (None, "") else 0.0,
                 float(row["heading_rad"])))
        except (TypeError, ValueError):
            raise EndsError(f"{path}:{line}: expected numbers in "
                            f"{', '.join(c for c in REQUIRED if c != 'termination')} and du_acc") from None
    if not rows:
        raise EndsError(f"{path}: the trace holds no steps")
    out = {}
    for seed, steps in rows.items():
        steps.sort(key=lambda r: r[0])
        cols = list(zip(*steps))
        out[seed] = {"step": np.array(cols[0]), "rc_steps": np.array(cols[6]),
                     "x": np.array(cols[1]), "y": np.array(cols[2]), "speed": np.array(cols[3]),
                     "acc": np.array(cols[4]), "steer": np.array(cols[5]), "rc": cols[6][-1], "end": cols[7][-1],
                     "du_acc": np.array(cols[8]), "heading": np.array(cols[9])}
    return out


class LaneSegments:
    """Every lane's polyline pieces of a net in flat arrays, for nearest-piece queries on many points
    at once: starts a [M, 2] and ends b [M, 2] (m), the lane of each piece (an index into ids) and
    its direction (rad, counter-clockwise from +x). A lane of a single point is one piece of length
    0 (direction 0)."""

    def __init__(self, lanes: Dict[str, np.ndarray]):
        if not lanes:
            raise EndsError("the net has no lanes")
        self.ids = list(lanes)
        pieces = [(shape[:-1], shape[1:]) if len(shape) >= 2 else (shape, shape) for shape in lanes.values()]
        self.a = np.concatenate([a for a, _ in pieces])
        self.b = np.concatenate([b for _, b in pieces])
        self.owner = np.concatenate([np.full(len(a), i) for i, (a, _) in enumerate(pieces)])
        self.d = self.b - self.a                                                # [M, 2]
        self.length2 = np.where((self.d ** 2).sum(1) > 0, (self.d ** 2).sum(1), 1.0)  # [M], 1 for a point
        self.direction = np.arctan2(self.d[:, 1], self.d[:, 0])

    def nearest(self, points: np.ndarray) -> (np.ndarray, np.ndarray):
        """For each of points [K, 2]: the index of its nearest piece [K] (the first of equals) and the
        distance to it (m) [K]. In chunks of 256 points, so that a long trace on a large net stays
        within a few tens of MB."""
        d, length2 = self.d, self.length2
        piece, dist = np.empty(len(points), dtype=int), np.empty(len(points))
        for lo in range(0, len(points), 256):
            rel = points[lo:lo + 256, None, :] - self.a[None, :, :]            # [k, M, 2]
            t = np.clip((rel * d[None]).sum(2) / length2[None], 0.0, 1.0)      # [k, M]
            gap2 = ((rel - t[:, :, None] * d[None]) ** 2).sum(2)
            piece[lo:lo + 256] = np.argmin(gap2, axis=1)
            dist[lo:lo + 256] = np.sqrt(gap2[np.arange(len(gap2)), piece[lo:lo + 256]])
        return piece, dist

    def nearest_lane(self, p: np.ndarray) -> (str, float):
        """The lane nearest to point p [2] and the distance to it (m)."""
        piece, dist = self.nearest(p[None, :])
        return self.ids[self.owner[piece[0]]], float(dist[0])


def distance_to_polyline(p: np.ndarray, shape: np.ndarray) -> float:
    """Shortest distance (m) from point p [2] to the polyline shape [N, 2]."""
    return LaneSegments({"": shape}).nearest_lane(p)[1]


def peak_heading_error(heading: np.ndarray, piece: np.ndarray, segments: LaneSegments) -> (float, int):
    """The largest |heading - direction of the nearest piece| (rad, wrapped to [0, pi]) over an
    episode's steps, given each step's nearest piece (LaneSegments.nearest), and the index of the
    step where it happens (the first of equals)."""
    diff = np.abs(np.angle(np.exp(1j * (heading - segments.direction[piece]))))
    k = int(np.argmax(diff))
    return float(diff[k]), k


def ring_side(p: np.ndarray, lanes: Dict[str, np.ndarray], widths: Dict[str, float]) -> Optional[str]:
    """Where p lies across the ring: 'inside', 'on' or 'outside' its surface and the radial offset
    from the surface's middle (m, positive outwards), as "on, +4.2 m"; None on a net without a ring
    (edges O<k>_ring…; their junction lanes are not used here). The ring's centre is the
    least-squares circle through all its lane points (Kasa's fit); a lane's radius is the mean
    distance of its points from that centre, and the surface runs from the inner lane's radius less
    half its width to the outer lane's radius plus half its width."""
    ring = {lid: s for lid, s in lanes.items() if RING.match(lid) and not lid.startswith(":")}
    if not ring:
        return None
    pts = np.concatenate(list(ring.values()))
    # x^2 + y^2 + D x + E y + F = 0 in the least-squares sense; the centre is (-D/2, -E/2)
    design = np.column_stack([pts, np.ones(len(pts))])
    coef = np.linalg.lstsq(design, -(pts ** 2).sum(1), rcond=None)[0]
    centre = -0.5 * coef[:2]
    radius = {lid: float(np.linalg.norm(s - centre, axis=1).mean()) for lid, s in ring.items()}
    inner, outer = min(radius, key=radius.get), max(radius, key=radius.get)
    lo, hi = radius[inner] - 0.5 * widths[inner], radius[outer] + 0.5 * widths[outer]
    r = float(np.linalg.norm(p - centre))
    side = "inside" if r < lo else ("outside" if r > hi else "on")
    return f"{side}, {r - 0.5 * (lo + hi):+.1f} m"


def road_of(lane_id: str) -> str:
    """A lane's road: its id without the trailing lane index (`:O1_ring1_0_2` -> `:O1_ring1_0`)."""
    return lane_id.rsplit("_", 1)[0] if "_" in lane_id else lane_id


def nets_of_scenario(scenario: str, seeds: List[int], lidarad: str) -> Dict[int, str]:
    """The net of each seed, as `lidarad scenarios show` prints it ("seed N: net PATH")."""
    try:
        r = subprocess.run([lidarad, "scenarios", "show", scenario, "--seeds", *map(str, seeds)],
                           capture_output=True, text=True)
    except OSError as e:
        raise EndsError(f"{lidarad}: cannot run it ({e.strerror}); give --lidarad or --net") from None
    if r.returncode != 0:
        raise EndsError(f"{lidarad} scenarios show {scenario} failed: {r.stderr.strip()}")
    nets = {int(m.group(1)): m.group(2) for m in re.finditer(r"seed (\d+): net (\S+)", r.stdout)}
    missing = sorted(set(seeds) - set(nets))
    if missing:
        raise EndsError(f"{scenario}: lidarad scenarios show named no net for seed(s) {', '.join(map(str, missing))}")
    return nets


def episode_ends(episodes: Dict[int, dict], nets: Dict[int, str], bound: float,
                 max_residual: Optional[float] = None) -> dict:
    """The per-episode rows, the terminations by road, the commands' shares of steps at bound, the
    braking share and median speed, the median and largest peak heading error (rad), and (with
    max_residual, the bound delta of LIDAR-AD's du, when the trace's du_acc is not all 0) the
    residual's shares at its bound ("residual", else None)."""
    rows, by_road = [], Counter()
    lanes_cache: Dict[str, tuple] = {}
    for seed in sorted(episodes):
        e = episodes[seed]
        if seed not in nets:
            raise EndsError(f"no net for seed {seed} (give --scenario or --net {seed}=NET.xml)")
        if nets[seed] not in lanes_cache:
            lanes, widths = read_lanes(nets[seed])
            lanes_cache[nets[seed]] = (lanes, widths, LaneSegments(lanes))
        lanes, widths, segments = lanes_cache[nets[seed]]
        p = np.array([e["x"][-1], e["y"][-1]])
        # one nearest-piece query for every step: the last one gives the lane the episode ends nearest
        piece, piece_dist = segments.nearest(np.column_stack([e["x"], e["y"]]))
        lane, dist = segments.ids[segments.owner[piece[-1]]], float(piece_dist[-1])
        peak, at = peak_heading_error(e["heading"], piece, segments)
        rows.append({"seed": seed, "end": e["end"], "rc": e["rc"], "lane": lane, "distance": dist,
                     "speed_end": float(e["speed"][-1]), "speed_peak": float(e["speed"].max()),
                     "heading_error_peak": peak, "heading_error_peak_step": int(e["step"][at]),
                     "heading_error_peak_rc": float(e["rc_steps"][at]),
                     "ring": ring_side(p, lanes, widths) if RING.match(lane) else None})
        by_road[(e["end"], road_of(lane))] += 1
    acc = np.concatenate([e["acc"] for e in episodes.values()])
    steer = np.concatenate([e["steer"] for e in episodes.values()])
    speed = np.concatenate([e["speed"] for e in episodes.values()])
    du_acc = np.concatenate([e["du_acc"] for e in episodes.values()])
    throttle_at_bound = acc >= bound
    at_bound = {"throttle": float(throttle_at_bound.mean()), "brake": float((acc <= -bound).mean()),
                "steer": float((np.abs(steer) >= bound).mean())}
    residual = None
    if max_residual is not None and np.any(du_acc != 0.0):
        pushing = du_acc >= 0.9 * max_residual
        residual = {"pinned": float((du_acc >= 0.98 * max_residual).mean()),
                    "pushing_at_throttle_bound": float(pushing[throttle_at_bound].mean())
                    if throttle_at_bound.any() else None}
    peaks = np.array([r["heading_error_peak"] for r in rows])
    return {"rows": rows, "by_road": by_road, "at_bound": at_bound, "steps": int(acc.size),
            "heading_error_peak": {"median": float(np.median(peaks)), "max": float(peaks.max())},
            "braking": float((acc < 0.0).mean()), "median_speed": float(np.median(speed)), "residual": residual}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m analysis.episode_ends", description=__doc__.split("\n\n")[0])
    ap.add_argument("trace", help="per-step trace CSV of lidarad eval --trace")
    ap.add_argument("--scenario", help="scenario YAML of the trace (its nets come from lidarad scenarios show)")
    ap.add_argument("--lidarad", default=str(Path(__file__).resolve().parents[1] / "build" / "apps" / "lidarad"),
                    help="lidarad binary for --scenario (default: build/apps/lidarad)")
    ap.add_argument("--net", action="append", default=[], metavar="SEED=NET.xml", help="the SUMO net of one seed")
    ap.add_argument("--bound", type=float, default=0.979,
                    help="a command at or beyond this magnitude counts as at its bound (default 0.979: eps 0.02)")
    ap.add_argument("--max-residual", type=float, metavar="DELTA",
                    help="LIDAR-AD's rawm.max_residual: print the throttle residual's shares at its bound")
    a = ap.parse_args(argv)
    if not 0.0 < a.bound <= 1.0:
        print("analysis.episode_ends: --bound must lie in (0, 1]", file=sys.stderr)
        return 2
    if a.max_residual is not None and not a.max_residual > 0.0:
        print("analysis.episode_ends: --max-residual must be > 0", file=sys.stderr)
        return 2
    try:
        episodes = read_trace(a.trace)
        nets: Dict[int, str] = {}
        for item in a.net:
            seed, sep, path = item.partition("=")
            if not sep or not seed.strip().isdigit():
                raise EndsError(f"--net {item}: expected SEED=NET.xml")
            nets[int(seed)] = path
        if a.scenario:
            wanted = sorted(set(episodes) - set(nets))
            if wanted:
                nets.update(nets_of_scenario(a.scenario, wanted, a.lidarad))
        out = episode_ends(episodes, nets, a.bound, a.max_residual)
    except TraceError as err:
        print(f"analysis.episode_ends: {err}", file=sys.stderr)
        return 2
    ring = any(r["ring"] for r in out["rows"])
    print("| seed | end | RC % | nearest lane | distance m | speed at end km/h | peak km/h | peak heading error ° "
          "| at step | RC % there |" + (" ring |" if ring else ""))
    print("|---:|---|---:|---|---:|---:|---:|---:|---:|---:|" + ("---|" if ring else ""))
    for r in out["rows"]:
        print(f"| {r['seed']} | {r['end']} | {100 * r['rc']:.1f} | `{r['lane']}` | {r['distance']:.1f} | "
              f"{r['speed_end']:.1f} | {r['speed_peak']:.1f} | {np.degrees(r['heading_error_peak']):.1f} | "
              f"{r['heading_error_peak_step']} | {100 * r['heading_error_peak_rc']:.1f} |"
              + (f" {r['ring'] or ''} |" if ring else ""))
    print()
    print("| end | road | episodes |")
    print("|---|---|---:|")
    for (end, road), n in sorted(out["by_road"].items(), key=lambda kv: (-kv[1], kv[0])):
        print(f"| {end} | `{road}` | {n} |")
    print()
    b = out["at_bound"]
    print(f"steps at the bound ({a.bound:g}) of {out['steps']}: throttle {100 * b['throttle']:.1f} %, "
          f"brake {100 * b['brake']:.1f} %, steering {100 * b['steer']:.1f} %")
    print(f"braking (acc < 0) on {100 * out['braking']:.1f} % of the steps; median speed {out['median_speed']:.1f} km/h")
    h = out["heading_error_peak"]
    print(f"peak heading error per episode: median {np.degrees(h['median']):.1f}°, "
          f"largest {np.degrees(h['max']):.1f}°")
    res = out["residual"]
    if res is not None:
        share = res["pushing_at_throttle_bound"]
        print(f"throttle residual (delta {a.max_residual:g}): du_acc >= {0.98 * a.max_residual:g} on "
              f"{100 * res['pinned']:.1f} % of the steps; of the steps with the throttle at its bound, "
              + (f"du_acc >= {0.9 * a.max_residual:g} on {100 * share:.1f} %" if share is not None else "none"))
    elif a.max_residual is not None:
        print("throttle residual: the trace's du_acc is 0 throughout (no du columns, or not a LIDAR-AD policy)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
