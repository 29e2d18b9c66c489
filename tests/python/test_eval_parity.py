"""A seeded reset gives the same episode as `lidarad eval` with that seed: the reset observation
and the next 100 step observations, bit for bit, with IDM+MOBIL driving from Python."""

import os
import tempfile
import unittest

import numpy as np

import lidarad
from lidarad_test_util import ROUNDABOUT, read_trace_obs, run_lidarad

SEED = 10003
STEPS = 100


class EvalParity(unittest.TestCase):
    def test_idm_mobil_episode_matches_lidarad_eval(self):
        with tempfile.TemporaryDirectory() as tmp:
            trace = os.path.join(tmp, "obs.csv")
            run_lidarad("eval", "--policy", "idm-mobil", "--scenario", ROUNDABOUT, "--density", "0.2",
                        "--seed", str(SEED), "--episodes", "1", "--trace-obs", trace)
            rows = read_trace_obs(trace)
        self.assertGreater(len(rows), STEPS, "the eval episode is shorter than the comparison")
        self.assertEqual([(r[0], r[1]) for r in rows[:STEPS + 1]], [(SEED, k) for k in range(STEPS + 1)])

        with lidarad.make(ROUNDABOUT, density=0.2) as env:
            policy = lidarad.IdmMobilPolicy(env)
            self.assertEqual(policy.name, "idm-mobil")
            obs, info = env.reset(seed=SEED)
            self.assertEqual(info["env_seed"], SEED)
            for k in range(STEPS + 1):
                expected = rows[k][2]
                if obs.tobytes() != expected.tobytes():
                    bad = np.flatnonzero(obs != expected)
                    self.fail(f"observation {k} (0 = reset) differs from lidarad eval's at entries {bad[:10]}: "
                              f"{obs[bad[:5]]} vs {expected[bad[:5]]}")
                if k < STEPS:
                    obs, _, terminated, truncated, _ = env.step(policy.act(obs))
                    self.assertFalse(terminated or truncated)


if __name__ == "__main__":
    unittest.main()
