"""With gymnasium importable, the env is a gymnasium.Env and its spaces gymnasium.spaces.Box.

Debian 12 has no gymnasium package, so a stand-in (gymnasium_stub/) is put first on the path of a
child interpreter: this checks lidarad's wiring, not compatibility with a real gymnasium release.
"""

import os
import subprocess
import sys
import unittest

from lidarad_test_util import ROUNDABOUT

CHILD = f"""
import gymnasium, lidarad
env = lidarad.make({ROUNDABOUT!r}, density=0.0)
assert isinstance(env, gymnasium.Env), type(env).__mro__
assert type(env.observation_space) is gymnasium.spaces.Box
assert type(env.action_space) is gymnasium.spaces.Box
assert env.observation_space.shape == (259,) and env.action_space.shape == (2,)
obs, info = env.reset(seed=1)
assert obs.shape == (259,) and len(env.step([0.5, 0.0])) == 5
env.close()
print("ok")
"""


class GymnasiumBranch(unittest.TestCase):
    def test_env_and_spaces_are_gymnasiums(self):
        stub = os.path.join(os.path.dirname(os.path.abspath(__file__)), "gymnasium_stub")
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([stub, os.environ.get("PYTHONPATH", "")]))
        p = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, timeout=300)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(p.stdout.strip(), "ok")


if __name__ == "__main__":
    unittest.main()
