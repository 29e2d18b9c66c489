"""lidarad: the SUMO + ODE driving co-simulation as a Gymnasium-shaped Python env (docs/python.md).

    import lidarad
    env = lidarad.make("straight", density=0.0, seed=1)
    obs, info = env.reset()
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
"""

from ._core import BackendError, InputError
from .env import MAKE_DEFAULTS, LidaradEnv, make, scenario_path
from .policies import CheckpointPolicy, IdmMobilPolicy
from .spaces import Box
from .vector import SubprocVectorEnv

__all__ = ["make", "LidaradEnv", "SubprocVectorEnv", "IdmMobilPolicy", "CheckpointPolicy", "Box",
           "InputError", "BackendError", "MAKE_DEFAULTS", "scenario_path"]
