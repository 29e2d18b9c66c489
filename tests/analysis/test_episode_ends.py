"""Tests analysis/episode_ends.py: on a real roundabout net (the one `lidarad scenarios show` builds
for an evaluation seed), hand-made episodes that end on a ring lane, at the ring's centre, beyond
its outer lane and on the first block are matched to the right lane and ring side; the commands'
time at their bound, the braking share, the median speed and the throttle residual's shares at its
bound are counted exactly; on a real straight-road net, the peak heading error against the lanes'
direction is found; bad traces and nets are refused with file:line."""
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np

SOURCE_DIR = Path(os.environ.get("LIDARAD_SOURCE_DIR", Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(SOURCE_DIR))
LIDARAD_BIN = os.environ.get("LIDARAD_BIN", str(SOURCE_DIR / "build" / "apps" / "lidarad"))

from analysis import episode_ends as ee  # noqa: E402

HEADER = "seed,step,x_m,y_m,heading_rad,speed_kmh,acc,steer,reward,route_completion,lane,termination\n"


def write_trace(path: Path, episodes):
    """episodes: (seed, [(x, y, speed, acc, steer[, heading])], rc, termination) -> a trace of the eval
    format (heading 0 where a step gives none; the route completion rises linearly to rc, step k of n
    at rc k / n)."""
    lines = [HEADER]
    for seed, steps, rc, end in episodes:
        for k, (x, y, v, acc, steer, *heading) in enumerate(steps, 1):
            last = k == len(steps)
            lines.append(f"{seed},{k},{x},{y},{heading[0] if heading else 0},{v},{acc},{steer},0,"
                         f"{rc if last else rc * k / len(steps)},0,{end if last else 'none'}\n")
    path.write_text("".join(lines))


class Pieces(unittest.TestCase):
    def test_road_of_drops_the_lane_index(self):
        self.assertEqual(ee.road_of(":O1_ring1_0_2"), ":O1_ring1_0")
        self.assertEqual(ee.road_of("-O1_arm1_0"), "-O1_arm1")
        self.assertEqual(ee.road_of("plain"), "plain")

    def test_distance_to_a_polyline(self):
        shape = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
        self.assertAlmostEqual(ee.distance_to_polyline(np.array([5.0, 3.0]), shape), 3.0)
        self.assertAlmostEqual(ee.distance_to_polyline(np.array([13.0, 5.0]), shape), 3.0)
        self.assertAlmostEqual(ee.distance_to_polyline(np.array([-3.0, -4.0]), shape), 5.0)


class BadInput(unittest.TestCase):
    def run_main(self, text, *extra):
        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "trace.csv"
            p.write_text(text)
            r = subprocess.run([sys.executable, "-m", "analysis.episode_ends", str(p), *extra],
                               cwd=SOURCE_DIR, capture_output=True, text=True)
            return r.returncode, r.stderr

    def test_bad_traces_nets_and_options_are_refused(self):
        code, err = self.run_main("seed,step,x_m\n1,1,0\n")
        self.assertEqual(code, 2)
        self.assertIn("trace.csv:1: not a lidarad eval --trace file", err)
        self.assertIn("termination", err)
        code, err = self.run_main(HEADER + "1,1,0,0,0,x,0,0,0,0,0,none\n", "--net", "1=/nonexistent.net.xml")
        self.assertEqual(code, 2)
        self.assertIn("trace.csv:2: expected numbers", err)
        good = HEADER + "1,1,0,0,0,10,0,0,0,0.5,0,out_of_road\n"
        code, err = self.run_main(good, "--net", "1=/nonexistent.net.xml")
        self.assertEqual(code, 2)
        self.assertIn("/nonexistent.net.xml: no such net file", err)
        code, err = self.run_main(good, "--net", "one=/x.net.xml")
        self.assertEqual(code, 2)
        self.assertIn("expected SEED=NET.xml", err)
        code, err = self.run_main(good)
        self.assertEqual(code, 2)
        self.assertIn("no net for seed 1", err)
        code, err = self.run_main(good, "--bound", "1.5")
        self.assertEqual(code, 2)
        self.assertIn("--bound must lie in (0, 1]", err)


@unittest.skipUnless(Path(LIDARAD_BIN).is_file(), f"{LIDARAD_BIN} not built")
class RoundaboutNet(unittest.TestCase):
    def test_ends_are_matched_to_lanes_and_ring_sides(self):
        env = dict(os.environ, SUMO_HOME=os.environ.get("SUMO_HOME", "/usr/share/sumo"))
        scenario = str(SOURCE_DIR / "scenarios" / "roundabout.yaml")
        nets = ee.nets_of_scenario(scenario, [10000], LIDARAD_BIN)
        lanes, _ = ee.read_lanes(nets[10000])
        ring = {lid: s for lid, s in lanes.items() if ee.RING.match(lid) and not lid.startswith(":")}
        self.assertTrue(ring, "the roundabout net has no O<k>_ring lanes")
        # the procedural ring is a circle around the mean of the ring lanes' points (to ~1 m)
        centre = np.concatenate(list(ring.values())).mean(0)
        radius = {lid: np.linalg.norm(s - centre, axis=1).mean() for lid, s in ring.items()}
        outer = max(radius, key=radius.get)
        on_ring = ring[outer][len(ring[outer]) // 2]  # a point of the outer ring lane
        beyond = centre + (on_ring - centre) * (1.0 + 6.0 / np.linalg.norm(on_ring - centre))  # 6 m outside it
        first = next(lid for lid in lanes if lid.startswith("I0_main"))
        on_first = lanes[first][:2].mean(0)  # the middle of its first segment
        ramp = [(0.0, 0.0, 10.0 + k, acc, steer)
                for k, (acc, steer) in enumerate([(1.0, 0.0), (0.99, 0.5), (0.5, -1.0), (-1.0, 0.0)])]
        episodes = [(1, ramp + [(*on_ring, 40.0, 0.0, 0.0)], 0.5, "crash_vehicle"),
                    (2, ramp + [(*centre, 30.0, 0.0, 0.0)], 0.4, "out_of_road"),
                    (3, ramp + [(*beyond, 70.0, 0.0, 0.0)], 0.45, "out_of_road"),
                    (4, ramp + [(*on_first, 20.0, 0.0, 0.0)], 0.05, "out_of_road")]
        with tempfile.TemporaryDirectory() as d:
            trace = Path(d) / "trace.csv"
            write_trace(trace, episodes)
            out = ee.episode_ends(ee.read_trace(trace), {s: nets[10000] for s in (1, 2, 3, 4)}, 0.979)
            rows = {r["seed"]: r for r in out["rows"]}
            self.assertEqual(rows[1]["lane"], outer)
            self.assertLess(rows[1]["distance"], 1e-6)
            self.assertTrue(rows[1]["ring"].startswith("on, +"), rows[1]["ring"])  # the outer half
            self.assertEqual(rows[1]["speed_end"], 40.0)
            self.assertEqual(rows[1]["speed_peak"], 40.0)
            self.assertTrue(rows[3]["ring"].startswith("outside, +"), rows[3]["ring"])
            self.assertEqual(rows[3]["lane"], outer)
            self.assertAlmostEqual(rows[3]["distance"], 6.0, delta=0.5)
            self.assertEqual(rows[3]["speed_peak"], 70.0)
            self.assertEqual(rows[4]["lane"], first)
            self.assertIsNone(rows[4]["ring"])
            self.assertRegex(rows[2]["lane"], ee.RING)  # the centre's nearest lane is a ring lane
            self.assertTrue(rows[2]["ring"].startswith("inside, -"), rows[2]["ring"])
            self.assertEqual(rows[2]["rc"], 0.4)
            self.assertEqual(rows[2]["end"], "out_of_road")
            # 20 steps: throttle >= 0.979 at 2 per episode (1.0, 0.99), brake at 1, |steer| at 1
            self.assertEqual(out["steps"], 20)
            self.assertAlmostEqual(out["at_bound"]["throttle"], 8 / 20)
            self.assertAlmostEqual(out["at_bound"]["brake"], 4 / 20)
            self.assertAlmostEqual(out["at_bound"]["steer"], 4 / 20)
            self.assertEqual(sum(out["by_road"].values()), 4)
            self.assertEqual(out["by_road"][("out_of_road", ee.road_of(first))], 1)
            # the command line prints the same rows and the shares at the bound
            r = subprocess.run([sys.executable, "-m", "analysis.episode_ends", str(trace),
                                *[f"--net={s}={nets[10000]}" for s in (1, 2, 3, 4)]],
                               cwd=SOURCE_DIR, capture_output=True, text=True, env=env)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn(f"| 1 | crash_vehicle | 50.0 | `{outer}` | 0.0 | 40.0 | 40.0 | "
                          f"{np.degrees(rows[1]['heading_error_peak']):.1f} | "
                          f"{rows[1]['heading_error_peak_step']} | "
                          f"{100 * rows[1]['heading_error_peak_rc']:.1f} | {rows[1]['ring']} |", r.stdout)
            self.assertIn(f"| 4 | out_of_road | 5.0 | `{first}` |", r.stdout)
            self.assertIn("of 20: throttle 40.0 %, brake 20.0 %, steering 20.0 %", r.stdout)
            # 4 of 20 steps brake (acc -1.0); the speeds 10..13 (x4) and 40, 30, 70, 20 have median 12
            self.assertAlmostEqual(out["braking"], 4 / 20)
            self.assertAlmostEqual(out["median_speed"], 12.0)
            self.assertIsNone(out["residual"])  # no du columns
            self.assertIn("braking (acc < 0) on 20.0 % of the steps; median speed 12.0 km/h", r.stdout)

    def test_throttle_residual_shares_at_its_bound(self):
        env = dict(os.environ, SUMO_HOME=os.environ.get("SUMO_HOME", "/usr/share/sumo"))
        nets = ee.nets_of_scenario(str(SOURCE_DIR / "scenarios" / "roundabout.yaml"), [10000], LIDARAD_BIN)
        # (acc, du_acc) per step, delta 0.5: du >= 0.49 is pinned, du >= 0.45 pushes outwards
        steps = [(1.0, 0.50), (0.98, 0.46), (0.98, 0.2), (0.98, -0.1), (0.3, 0.49), (-0.5, -0.3), (0.0, 0.0), (0.2, 0.1)]
        lines = [HEADER.rstrip("\n") + ",du_acc,du_steer\n"]
        for k, (acc, du) in enumerate(steps, 1):
            last = k == len(steps)
            lines.append(f"7,{k},0,0,0,20,{acc},0,0,{0.3 if last else 0},0,{'out_of_road' if last else 'none'},{du},0\n")
        with tempfile.TemporaryDirectory() as d:
            trace = Path(d) / "trace.csv"
            trace.write_text("".join(lines))
            episodes = ee.read_trace(trace)
            out = ee.episode_ends(episodes, {7: nets[10000]}, 0.979, 0.5)
            self.assertAlmostEqual(out["residual"]["pinned"], 2 / 8)  # 0.50 and 0.49
            self.assertAlmostEqual(out["residual"]["pushing_at_throttle_bound"], 2 / 4)  # 0.50, 0.46 of 4 at the bound
            self.assertAlmostEqual(out["braking"], 1 / 8)
            self.assertIsNone(ee.episode_ends(episodes, {7: nets[10000]}, 0.979)["residual"])  # no delta given
            r = subprocess.run([sys.executable, "-m", "analysis.episode_ends", str(trace), f"--net=7={nets[10000]}",
                                "--max-residual", "0.5"], cwd=SOURCE_DIR, capture_output=True, text=True, env=env)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("du_acc >= 0.49 on 25.0 % of the steps; of the steps with the throttle at its bound, "
                          "du_acc >= 0.45 on 50.0 %", r.stdout)
            r = subprocess.run([sys.executable, "-m", "analysis.episode_ends", str(trace), f"--net=7={nets[10000]}",
                                "--max-residual", "0"], cwd=SOURCE_DIR, capture_output=True, text=True, env=env)
            self.assertEqual(r.returncode, 2)
            self.assertIn("--max-residual must be > 0", r.stderr)


@unittest.skipUnless(Path(LIDARAD_BIN).is_file(), f"{LIDARAD_BIN} not built")
class StraightNet(unittest.TestCase):
    def test_peak_heading_error_is_measured_against_the_lanes(self):
        env = dict(os.environ, SUMO_HOME=os.environ.get("SUMO_HOME", "/usr/share/sumo"))
        nets = ee.nets_of_scenario(str(SOURCE_DIR / "scenarios" / "straight.yaml"), [10000], LIDARAD_BIN)
        lanes, _ = ee.read_lanes(nets[10000])
        # a point in the middle of the longest non-junction lane, and that lane's direction there
        lane = max((lid for lid in lanes if not lid.startswith(":")),
                   key=lambda lid: np.linalg.norm(np.diff(lanes[lid], axis=0), axis=1).sum())
        shape = lanes[lane]
        k = len(shape) // 2 - 1 if len(shape) > 2 else 0
        p = 0.5 * (shape[k] + shape[k + 1])
        along = shape[k + 1] - shape[k]
        direction = float(np.arctan2(along[1], along[0]))
        # headings relative to the lane: +0.1, -0.3 (the peak), +0.25 and a full turn + 0.05 (wrapped)
        steps = [(*p, 30.0, 0.5, 0.0, direction + dh) for dh in (0.1, -0.3, 0.25, 2 * np.pi + 0.05)]
        still = [(*p, 30.0, 0.5, 0.0, direction)] * 3
        with tempfile.TemporaryDirectory() as d:
            trace = Path(d) / "trace.csv"
            write_trace(trace, [(1, steps, 0.9, "success"), (2, still, 0.9, "success")])
            out = ee.episode_ends(ee.read_trace(trace), {1: nets[10000], 2: nets[10000]}, 0.979)
            rows = {r["seed"]: r for r in out["rows"]}
            self.assertAlmostEqual(rows[1]["heading_error_peak"], 0.3, places=6)
            # the peak is at the second of four steps, where the route completion is 0.9 * 2 / 4
            self.assertEqual(rows[1]["heading_error_peak_step"], 2)
            self.assertAlmostEqual(rows[1]["heading_error_peak_rc"], 0.45)
            self.assertEqual(rows[2]["heading_error_peak_step"], 1)  # all equal: the first
            self.assertAlmostEqual(rows[2]["heading_error_peak"], 0.0, places=6)
            self.assertAlmostEqual(out["heading_error_peak"]["median"], 0.15, places=6)
            self.assertAlmostEqual(out["heading_error_peak"]["max"], 0.3, places=6)
            r = subprocess.run([sys.executable, "-m", "analysis.episode_ends", str(trace), f"--net=1={nets[10000]}",
                                f"--net=2={nets[10000]}"], cwd=SOURCE_DIR, capture_output=True, text=True, env=env)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("| 17.2 | 2 | 45.0 |", r.stdout)
            self.assertIn("peak heading error per episode: median 8.6°, largest 17.2°", r.stdout)
