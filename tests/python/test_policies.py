"""lidarad's policies from Python: IDM+MOBIL drives an episode to the goal, and a checkpoint
written by `lidarad train` acts from Python exactly as `lidarad eval --checkpoint` acts with it."""

import os
import tempfile
import unittest

import numpy as np

import lidarad
from lidarad_test_util import ROUNDABOUT, STRAIGHT, read_trace_obs, run_lidarad


class Policies(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        # a tiny PPO run: what matters is that its checkpoint loads and acts as in the program
        cls.run_dir = os.path.join(cls.tmp.name, "ppo")
        run_lidarad("train", "--agent", "ppo", "--scenario", STRAIGHT, "--density", "0", "--steps", "300",
                    "--seed", "1", "--eval-every", "0", "--eval-episodes", "1", "--out", cls.run_dir)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_idm_mobil_reaches_the_destination(self):
        with lidarad.make(ROUNDABOUT, density=0.1) as env:
            policy = lidarad.IdmMobilPolicy(env)
            for seed in (10000, 10001):
                obs, _ = env.reset(seed=seed)
                done = False
                while not done:
                    action = policy(obs)
                    self.assertEqual((action.dtype, action.shape), (np.float64, (2,)))
                    obs, _, terminated, truncated, info = env.step(action)
                    done = terminated or truncated
                self.assertTrue(info["arrive_dest"], info)
                self.assertGreater(info["route_completion"], 0.9)

    def test_checkpoint_acts_as_in_lidarad_eval(self):
        seed = 10000
        trace = os.path.join(self.tmp.name, "obs.csv")
        run_lidarad("eval", "--checkpoint", self.run_dir, "--scenario", STRAIGHT, "--density", "0",
                    "--seed", str(seed), "--episodes", "1", "--trace-obs", trace)
        rows = read_trace_obs(trace)
        n = min(len(rows), 101)
        with lidarad.make(STRAIGHT, density=0.0) as env:
            policy = lidarad.CheckpointPolicy(self.run_dir, env)
            self.assertEqual(policy.name, "ppo")
            obs, _ = env.reset(seed=seed)
            for k in range(n):
                self.assertEqual(obs.tobytes(), rows[k][2].tobytes(), f"observation {k} (0 = reset)")
                if k + 1 < n:
                    action = policy.act(obs)
                    self.assertTrue(np.all(np.abs(action) <= 1.0))
                    obs = env.step(action)[0]

    def test_bad_checkpoint_and_obs(self):
        with lidarad.make(STRAIGHT, density=0.0) as env:
            with self.assertRaisesRegex(ValueError, "not a training run|missing|checkpoint"):
                lidarad.CheckpointPolicy(os.path.join(self.tmp.name, "nothing_here"), env)
            policy = lidarad.CheckpointPolicy(self.run_dir, env)
            with self.assertRaisesRegex(RuntimeError, "before the env's first reset"):
                policy.act(np.zeros(259, np.float32))
            env.reset(seed=1)
            with self.assertRaisesRegex(ValueError, r"shape \(259,\)"):
                policy.act(np.zeros(10, np.float32))
            with self.assertRaisesRegex(TypeError, "lidarad.make"):
                lidarad.IdmMobilPolicy(object())


if __name__ == "__main__":
    unittest.main()
