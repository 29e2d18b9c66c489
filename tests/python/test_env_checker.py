"""Gymnasium's env-checker rules (gymnasium.utils.env_checker.check_env and its passive checker),
checked by our own code since Debian 12 has no gymnasium package: the spaces, the reset/step
signatures and return types, seeding, determinism, and the dtype and bounds of every observation.
"""

import inspect
import math
import unittest

import numpy as np

import lidarad
from lidarad.spaces import gymnasium
from lidarad_test_util import ROUNDABOUT

METADRIVE_INFO_KEYS = {
    "route_completion": float, "arrive_dest": bool, "out_of_road": bool, "crash_vehicle": bool,
    "crash_object": bool, "crash": bool, "max_step": bool, "velocity": float, "cost": float,
    "step_reward": float, "steering": float, "acceleration": float, "env_seed": int,
    "episode_length": int, "episode_reward": float,
}


def same_step(a, b):
    """Gymnasium's data_equivalence for step results: bit-equal arrays, equal scalars and dicts."""
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(same_step(x, y) for x, y in zip(a, b))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same_step(a[k], b[k]) for k in a)
    return type(a) is type(b) and a == b


class EnvCheckerRules(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.env = lidarad.make(ROUNDABOUT, density=0.2, horizon=200)

    @classmethod
    def tearDownClass(cls):
        cls.env.close()

    def check_obs(self, obs, where):
        space = self.env.observation_space
        self.assertIsInstance(obs, np.ndarray, where)
        self.assertEqual(obs.dtype, np.float32, where)
        self.assertEqual(obs.shape, space.shape, where)
        self.assertTrue(np.all(np.isfinite(obs)), where)
        self.assertTrue(np.all(obs >= space.low) and np.all(obs <= space.high), f"{where}: obs out of [0, 1]")
        self.assertTrue(space.contains(obs), where)

    def test_spaces(self):
        obs_space, act_space = self.env.observation_space, self.env.action_space
        self.assertEqual(obs_space.shape, (259,))
        self.assertEqual(obs_space.dtype, np.float32)
        self.assertEqual(obs_space.low.shape, obs_space.shape)
        self.assertEqual(obs_space.high.shape, obs_space.shape)
        self.assertTrue(np.all(obs_space.low == 0.0) and np.all(obs_space.high == 1.0))
        self.assertEqual(act_space.shape, (2,))
        self.assertEqual(act_space.dtype, np.float32)
        # the checker asks for a symmetric, normalised action space
        self.assertTrue(np.all(act_space.low == -1.0) and np.all(act_space.high == 1.0))
        act_space.seed(7)
        for _ in range(20):
            a = act_space.sample()
            self.assertEqual(a.dtype, np.float32)
            self.assertTrue(act_space.contains(a))
        self.assertFalse(act_space.contains(np.array([1.5, 0.0], np.float32)))
        self.assertFalse(act_space.contains(np.zeros(3, np.float32)))
        if gymnasium is not None:
            self.assertIsInstance(obs_space, gymnasium.spaces.Box)
            self.assertIsInstance(self.env, gymnasium.Env)
        else:
            self.assertIsInstance(obs_space, lidarad.Box)

    def test_observation_groups_cover_the_vector(self):
        groups = self.env.observation_groups
        self.assertEqual([g[0] for g in groups], ["ego", "navigation", "lidar"])
        self.assertEqual(sum(g[2] for g in groups), 259)

    def test_signatures(self):
        reset = inspect.signature(self.env.reset).parameters
        for name in ("seed", "options"):
            self.assertIn(name, reset)
            self.assertEqual(reset[name].default, None)
            self.assertEqual(reset[name].kind, inspect.Parameter.KEYWORD_ONLY)
        step = list(inspect.signature(self.env.step).parameters)
        self.assertEqual(step, ["action"])
        self.assertIn("render_modes", self.env.metadata)
        self.assertIsNone(self.env.render_mode)
        self.assertIs(self.env.unwrapped, self.env)

    def test_reset_returns_obs_and_info(self):
        result = self.env.reset(seed=3)
        self.assertIsInstance(result, tuple)
        self.assertEqual(len(result), 2)
        obs, info = result
        self.check_obs(obs, "reset")
        self.assertIsInstance(info, dict)
        self.assertEqual(info["env_seed"], 3)
        obs, info = self.env.reset(seed=4, options={})
        self.check_obs(obs, "reset with options={}")

    def test_reset_seeding(self):
        obs1, _ = self.env.reset(seed=123)
        rng_123 = self.env.np_random.bit_generator.state
        obs2, _ = self.env.reset(seed=123)
        self.assertEqual(obs1.tobytes(), obs2.tobytes())
        self.assertEqual(self.env.unwrapped._np_random.bit_generator.state, rng_123)
        self.env.reset(seed=456)
        self.assertNotEqual(self.env.unwrapped._np_random.bit_generator.state, rng_123)
        # without a seed the generator goes on (it is not reseeded)
        self.env.reset(seed=123)
        _, info = self.env.reset()
        self.assertNotEqual(self.env.unwrapped._np_random.bit_generator.state, rng_123)
        start, count = self.env.train_seeds
        self.assertTrue(start <= info["env_seed"] < start + count)

    def test_step_determinism(self):
        actions = [np.array([0.8, 0.05], np.float32), np.array([0.3, -0.1], np.float32), np.array([-0.2, 0.0], np.float32)]
        runs = []
        for _ in range(2):
            self.env.reset(seed=123)
            runs.append([self.env.step(a) for a in actions])
        for first, second in zip(*runs):
            self.assertTrue(same_step(first, second))

    def test_step_return_types_and_every_observation_in_bounds(self):
        self.env.action_space.seed(11)
        obs, _ = self.env.reset(seed=10000)
        self.check_obs(obs, "reset")
        steps, done = 0, False
        while not done:
            result = self.env.step(self.env.action_space.sample())
            self.assertIsInstance(result, tuple)
            self.assertEqual(len(result), 5)
            obs, reward, terminated, truncated, info = result
            steps += 1
            self.check_obs(obs, f"step {steps}")
            self.assertIsInstance(reward, float)
            self.assertTrue(math.isfinite(reward))
            self.assertIsInstance(terminated, bool)
            self.assertIsInstance(truncated, bool)
            self.assertIsInstance(info, dict)
            for key, kind in METADRIVE_INFO_KEYS.items():
                self.assertIsInstance(info[key], kind, key)
            self.assertEqual(info["episode_length"], steps)
            self.assertEqual(info["max_step"], truncated)
            done = terminated or truncated
        self.assertLessEqual(steps, 200)
        if truncated:
            self.assertEqual(info["termination"], "horizon")
        else:
            self.assertTrue(info["arrive_dest"] or info["out_of_road"] or info["crash_vehicle"] or info["physics_error"])

    def test_observations_are_fresh_arrays_without_a_copy(self):
        obs0, _ = self.env.reset(seed=5)
        kept = obs0.copy()
        obs1 = self.env.step(np.array([1.0, 0.0]))[0]
        self.env.step(np.array([1.0, 0.0]))
        # each step's array is its own (a later step does not write into it) ...
        self.assertEqual(obs0.tobytes(), kept.tobytes())
        self.assertFalse(np.shares_memory(obs0, obs1))
        # ... and it wraps the env's buffer (numpy does not own the data: no copy was made)
        self.assertFalse(obs1.flags["OWNDATA"])
        self.assertIsNotNone(obs1.base)

    def test_actions_of_other_dtypes_and_sequences(self):
        self.env.reset(seed=6)
        for a in ([0.5, 0.0], (0.5, 0.0), np.array([0.5, 0.0], np.float64), np.array([1, 0], np.int64)):
            self.assertEqual(len(self.env.step(a)), 5)
        # values outside [-1, 1] are clipped, as MetaDrive clips them
        _, _, _, _, info = self.env.step(np.array([5.0, -3.0]))
        self.assertEqual((info["acceleration"], info["steering"]), (1.0, -1.0))


if __name__ == "__main__":
    unittest.main()
