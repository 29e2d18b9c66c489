"""Bad input raises a Python exception with a clear message, never a crash: wrong action shape,
NaN, stepping after the episode ended, unknown keywords, a second libsumo env in one process."""

import unittest

import numpy as np

import lidarad
from lidarad_test_util import ROUNDABOUT


class BadActions(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.env = lidarad.make(ROUNDABOUT, density=0.1, horizon=5)

    @classmethod
    def tearDownClass(cls):
        cls.env.close()

    def test_wrong_shape(self):
        self.env.reset(seed=1)
        for bad in (np.zeros(3), np.zeros((1, 2)), np.zeros((2, 1)), 0.5, [], [0.1]):
            with self.assertRaisesRegex(ValueError, r"shape \(2,\)"):
                self.env.step(bad)
        with self.assertRaisesRegex(ValueError, "2 numbers"):
            self.env.step("ab")
        # nothing was stepped: the next good action is step 1
        self.assertEqual(self.env.step([0.1, 0.0])[4]["episode_length"], 1)

    def test_non_finite(self):
        self.env.reset(seed=1)
        for bad in ([np.nan, 0.0], [0.0, np.inf], np.array([-np.inf, np.nan], np.float32)):
            with self.assertRaisesRegex(ValueError, "finite"):
                self.env.step(bad)
        self.assertEqual(self.env.step([0.1, 0.0])[4]["episode_length"], 1)

    def test_step_after_the_episode_ended(self):
        self.env.reset(seed=1)
        done = False
        while not done:
            _, _, terminated, truncated, info = self.env.step([0.0, 0.0])
            done = terminated or truncated
        self.assertTrue(truncated)
        self.assertEqual(info["episode_length"], 5)
        with self.assertRaisesRegex(RuntimeError, "after the episode ended.*reset"):
            self.env.step([0.0, 0.0])
        self.env.reset(seed=2)
        self.assertEqual(len(self.env.step([0.0, 0.0])), 5)

    def test_bad_reset_arguments(self):
        with self.assertRaisesRegex(ValueError, "unknown options"):
            self.env.reset(options={"start": 3})
        for bad in (-1, 1.5, "3", True):
            with self.assertRaisesRegex(TypeError, "seed"):
                self.env.reset(seed=bad)
        with self.assertRaises(TypeError):
            self.env.reset(3)


class BadMake(unittest.TestCase):
    def test_unknown_keyword(self):
        with self.assertRaisesRegex(TypeError, r"unknown keyword argument\(s\) 'densty' \(did you mean 'density'\?\)"):
            lidarad.make(ROUNDABOUT, densty=0.1)

    def test_bad_values(self):
        with self.assertRaisesRegex(ValueError, "density"):
            lidarad.make(ROUNDABOUT, density=1.5)
        with self.assertRaisesRegex(TypeError, "density must be a number"):
            lidarad.make(ROUNDABOUT, density="high")
        with self.assertRaisesRegex(ValueError, "backend"):
            lidarad.make(ROUNDABOUT, backend="carla")
        with self.assertRaisesRegex(ValueError, "horizon"):
            lidarad.make(ROUNDABOUT, horizon=0)
        with self.assertRaisesRegex(ValueError, "gaussian_noise|noise"):
            lidarad.make(ROUNDABOUT, lidar_noise=-1.0)
        with self.assertRaisesRegex(ValueError, "render_mode"):
            lidarad.make(ROUNDABOUT, render_mode="human")
        with self.assertRaisesRegex(FileNotFoundError, "no_such_scenario"):
            lidarad.make("no_such_scenario")

    def test_scenario_by_name(self):
        with lidarad.make("roundabout_net", density=0.0) as env:
            self.assertEqual(env.scenario_file, ROUNDABOUT)


class OneLibsumoPerProcess(unittest.TestCase):
    def test_second_libsumo_env(self):
        env = lidarad.make(ROUNDABOUT, density=0.1)
        env.reset(seed=1)
        with self.assertRaisesRegex(ValueError, "one simulation per process.*backend=\"traci\".*SubprocVectorEnv"):
            lidarad.make(ROUNDABOUT, density=0.1)
        # the first env is unharmed, and after close() a new one can be made
        self.assertEqual(len(env.step([0.5, 0.0])), 5)
        env.close()
        env.close()
        with self.assertRaisesRegex(RuntimeError, "closed"):
            env.step([0.5, 0.0])
        with self.assertRaisesRegex(RuntimeError, "closed"):
            env.reset(seed=1)
        again = lidarad.make(ROUNDABOUT, density=0.1)
        obs, _ = again.reset(seed=1)
        self.assertEqual(obs.shape, (259,))
        again.close()

    def test_step_before_reset(self):
        env = lidarad.make(ROUNDABOUT, density=0.1)
        try:
            with self.assertRaisesRegex(RuntimeError, "before reset"):
                env.step([0.0, 0.0])
        finally:
            env.close()


if __name__ == "__main__":
    unittest.main()
