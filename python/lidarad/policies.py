"""lidarad's evaluation policies acting in a Python loop: IDM+MOBIL and trained checkpoints.

Each is bound to one env made by lidarad.make and begins a new episode of the policy when that env
was reset since its last act(). act(obs) returns [acc, steer] as float64 of shape (2,): the C++
policy's exact values, so stepping with them gives `lidarad eval`'s episode bit for bit (cast to
float32 to store them beside env.action_space samples).
"""

from . import _core


def _core_env(env):
    core = getattr(getattr(env, "unwrapped", env), "_core", None)
    if core is None:
        raise TypeError(f"expected an env made by lidarad.make(...); got {type(env).__name__}")
    return core


class _BoundPolicy:
    def __init__(self, core_policy):
        self._policy = core_policy

    @property
    def name(self):
        """The policy's name: idm-mobil, or the agent's (sac, ppo, dreamerv3, lidar-ad, ...)."""
        return self._policy.name

    def act(self, obs):
        """[acc, steer] (float64, shape (2,)) for observation `obs` of the env's current step."""
        return self._policy.act(obs)

    __call__ = act


class IdmMobilPolicy(_BoundPolicy):
    """The rule-based baseline (IDM + MOBIL + Stanley, cosim/idm_mobil_driver.h) driving `env`.

    It reads the env's privileged state (road map, route, nearby vehicles), not `obs`.
    """

    def __init__(self, env):
        super().__init__(_core.idm_mobil_policy(_core_env(env)))


class CheckpointPolicy(_BoundPolicy):
    """A trained agent saved by `lidarad train` (a run directory or runs/NAME/checkpoints/step_N).

    explore=False acts with the policy's mode (the evaluation protocol, `lidarad eval
    --checkpoint`); True samples the exploring policy (`--stochastic`).
    """

    def __init__(self, checkpoint, env, explore=False):
        super().__init__(_core.checkpoint_policy(str(checkpoint), _core_env(env), bool(explore)))
