"""Several envs at once: SubprocVectorEnv (one process per env) and TraCI envs in one process."""

import unittest

import numpy as np

import lidarad
from lidarad_test_util import ROUNDABOUT


class SubprocVector(unittest.TestCase):
    def test_two_workers_match_single_envs(self):
        with lidarad.SubprocVectorEnv(2, ROUNDABOUT, density=0.1) as venv:
            self.assertEqual(venv.observation_space.shape, (2, 259))
            self.assertEqual(venv.single_action_space.shape, (2,))
            obs, infos = venv.reset(seed=10000)
            self.assertEqual((obs.shape, obs.dtype), ((2, 259), np.float32))
            self.assertEqual([i["env_seed"] for i in infos], [10000, 10001])
            actions = np.tile(np.array([[0.6, 0.0]], np.float32), (2, 1))
            for _ in range(10):
                obs, rewards, terminated, truncated, infos = venv.step(actions)
            self.assertEqual((rewards.shape, terminated.dtype, truncated.dtype), ((2,), bool, bool))
            with self.assertRaisesRegex(ValueError, r"shape \(2, 2\)"):
                venv.step(np.zeros(2))
            with self.assertRaisesRegex(ValueError, "finite"):
                venv.step(np.full((2, 2), np.nan))
            vec_obs = obs
        # the same episodes in this process, one after the other
        with lidarad.make(ROUNDABOUT, density=0.1) as env:
            for i, seed in enumerate((10000, 10001)):
                env.reset(seed=seed)
                for _ in range(10):
                    single = env.step(np.array([0.6, 0.0], np.float32))[0]
                self.assertEqual(single.tobytes(), vec_obs[i].tobytes())

    def test_autoreset(self):
        with lidarad.SubprocVectorEnv(1, ROUNDABOUT, density=0.0, horizon=3) as venv:
            venv.reset(seed=5)
            for _ in range(2):
                _, _, _, truncated, infos = venv.step(np.zeros((1, 2)))
                self.assertFalse(truncated[0])
            _, _, _, truncated, infos = venv.step(np.zeros((1, 2)))
            self.assertTrue(truncated[0])
            self.assertEqual(infos[0]["final_info"]["episode_length"], 3)
            self.assertEqual(infos[0]["final_observation"].shape, (259,))
            self.assertEqual(infos[0]["episode_length"], 0)

    def test_worker_errors_reach_the_caller(self):
        with self.assertRaisesRegex(ValueError, "density"):
            lidarad.SubprocVectorEnv(1, ROUNDABOUT, density=3.0)
        with self.assertRaisesRegex(TypeError, "reset"):
            lidarad.SubprocVectorEnv(1, ROUNDABOUT, seed=1)


class TraciEnvs(unittest.TestCase):
    def test_two_traci_envs_in_one_process(self):
        a = lidarad.make(ROUNDABOUT, density=0.1, backend="traci")
        b = lidarad.make(ROUNDABOUT, density=0.1, backend="traci")
        try:
            oa, _ = a.reset(seed=10000)
            ob, _ = b.reset(seed=10000)
            self.assertEqual(oa.tobytes(), ob.tobytes())
            for _ in range(20):
                oa = a.step([0.6, 0.0])[0]
                ob = b.step([0.6, 0.0])[0]
            self.assertEqual(oa.tobytes(), ob.tobytes())
        finally:
            a.close()
            b.close()


if __name__ == "__main__":
    unittest.main()
