"""lidarad's evaluation policies acting in a Python loop: IDM+MOBIL and trained checkpoints."""

from . import _core


def _core_env(env):
    core = getattr(getattr(env, "unwrapped", env), "_core", None)
    if core is None:
        raise TypeError(f"expected an env made by lidarad.make(...); got {type(env).__name__}")
    return core


class IdmMobilPolicy:
    """The rule-based baseline (IDM + MOBIL + Stanley, cosim/idm_mobil_driver.h) driving `env`.

    It reads the env's privileged state (road map, route, nearby vehicles), so it is bound to one
    env; act(obs) returns [acc, steer] for the env's current step, as float64 of shape (2,): the
    C++ driver's exact values, so stepping with them gives `lidarad eval`'s episode bit for bit
    (cast to float32 to store it with actions of env.action_space's dtype).
    """

    def __init__(self, env):
        self._policy = _core.idm_mobil_policy(_core_env(env))

    @property
    def name(self):
        return self._policy.name

    def act(self, obs):
        return self._policy.act(obs)

    __call__ = act


class CheckpointPolicy:
    """A trained agent saved by `lidarad train` (a run directory or runs/NAME/checkpoints/step_N).

    explore=False acts with the policy's mode (the evaluation protocol); True samples the
    exploring policy. Bound to `env` so that recurrent agents begin a new episode at each reset.
    act(obs) returns [acc, steer] as float64 of shape (2,) (the agent's exact values).
    """

    def __init__(self, checkpoint, env, explore=False):
        self._policy = _core.checkpoint_policy(str(checkpoint), _core_env(env), bool(explore))

    @property
    def name(self):
        """The agent's name (sac, ppo, dreamerv3, lidar-ad, ...)."""
        return self._policy.name

    def act(self, obs):
        return self._policy.act(obs)

    __call__ = act
