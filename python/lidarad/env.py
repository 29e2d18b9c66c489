"""The driving env with Gymnasium's API (reset/step/close, observation_space/action_space)."""

import difflib
import numbers
import os

import numpy as np

from . import _core
from .spaces import box, gymnasium

_Base = gymnasium.Env if gymnasium is not None else object

# make()'s keyword arguments and their defaults (docs/python.md)
MAKE_DEFAULTS = {
    "density": None,        # traffic density in [0, 1]; None = the scenario's
    "seed": None,           # the first reset()'s episode seed (and the seed of np_random)
    "backend": "libsumo",   # "libsumo" (in process, one per process) or "traci" (a sumo server)
    "lidar_noise": 0.0,     # std of Gaussian noise on the normalised LiDAR readings
    "lidar_dropout": 0.0,   # probability that a LiDAR reading drops to 0
    "horizon": None,        # env steps before truncation; None = the scenario's (1000)
    "gui": False,           # run sumo-gui (implies backend="traci")
    "sumo_binary": None,    # TraCI server binary; None = sumo / sumo-gui on PATH
    "render_mode": None,    # Gymnasium's; only None (no rendering from Python yet)
}


def scenario_path(scenario):
    """`scenario` itself when it is a file, else the repository's scenarios/NAME.yaml."""
    scenario = os.fspath(scenario)
    if os.path.isfile(scenario):
        return os.path.abspath(scenario)
    name = scenario if scenario.endswith(".yaml") else scenario + ".yaml"
    candidate = os.path.join(_core.source_dir, "scenarios", name)
    if os.path.isfile(candidate):
        return candidate
    raise FileNotFoundError(f"scenario {scenario!r}: no such file (nor {candidate})")


def _check_number(name, value, allow_none):
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number{' or None' if allow_none else ''}; got {value!r}")
    return float(value)


class LidaradEnv(_Base):
    """One driving env: MetaDrive's task (docs/task.md) on a SUMO co-simulation.

    Observations: float32 arrays of shape (259,) in [0, 1] (9 ego, 10 navigation, 240 LiDAR).
    Actions: [acc, steer] in [-1, 1]^2 (clipped), float32 Box. One step = 0.1 s.
    Episode seeds: reset(seed=S) runs scenario seed S (the episode `lidarad eval --seed S` runs);
    reset() without a seed runs make()'s seed the first time, then a draw from the scenario's
    training seeds with np_random.
    """

    metadata = {"render_modes": [], "render_fps": 10}

    def __init__(self, scenario, **kwargs):
        unknown = [k for k in kwargs if k not in MAKE_DEFAULTS]
        if unknown:
            hints = [difflib.get_close_matches(k, MAKE_DEFAULTS, n=1) for k in unknown]
            hint = "".join(f" (did you mean {h[0]!r}?)" for h in hints if h)
            raise TypeError(f"make(): unknown keyword argument(s) {', '.join(map(repr, unknown))}{hint}; "
                            f"accepted: {', '.join(MAKE_DEFAULTS)}")
        args = dict(MAKE_DEFAULTS, **kwargs)
        if args["render_mode"] is not None:
            raise ValueError(f"render_mode must be None (lidarad renders no frames to Python); "
                             f"got {args['render_mode']!r}")
        self.render_mode = None
        seed = args["seed"]
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0):
            raise TypeError(f"seed must be a non-negative integer or None; got {seed!r}")
        if args["backend"] not in ("libsumo", "traci"):
            raise ValueError(f"backend must be 'libsumo' or 'traci'; got {args['backend']!r}")
        horizon = args["horizon"]
        if horizon is not None and (isinstance(horizon, bool) or not isinstance(horizon, numbers.Integral)):
            raise TypeError(f"horizon must be an integer or None; got {horizon!r}")

        o = _core.CoreEnvOptions()
        o.scenario = scenario_path(scenario)
        o.density = _check_number("density", args["density"], allow_none=True)
        o.backend = args["backend"]
        o.lidar_noise = _check_number("lidar_noise", args["lidar_noise"], allow_none=False)
        o.lidar_dropout = _check_number("lidar_dropout", args["lidar_dropout"], allow_none=False)
        o.horizon = None if horizon is None else int(horizon)
        o.gui = bool(args["gui"])
        o.sumo_binary = args["sumo_binary"] or ""
        self._core = _core.CoreEnv(o)
        self.observation_space = box(0.0, 1.0, (self._core.obs_dim,), np.float32)
        self.action_space = box(-1.0, 1.0, (2,), np.float32)
        self._np_random = np.random.default_rng(seed)
        self._first_seed = None if seed is None else int(seed)

    @property
    def np_random(self):
        """The env's generator (Gymnasium's np_random): reseeded by reset(seed=...)."""
        return self._np_random

    @np_random.setter
    def np_random(self, value):
        self._np_random = value

    def reset(self, *, seed=None, options=None):
        """Starts an episode; returns (obs, info). options: None or {} (no options yet)."""
        if options:
            raise ValueError(f"reset(): unknown options {sorted(options)}; lidarad's reset takes none")
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
                raise TypeError(f"seed must be a non-negative integer or None; got {seed!r}")
            self._np_random = np.random.default_rng(seed)
            episode_seed = int(seed)
        elif self._first_seed is not None:
            episode_seed = self._first_seed
        else:
            start, count = self._core.train_seeds
            episode_seed = start + int(self._np_random.integers(count))
        self._first_seed = None
        return self._core.reset(episode_seed)

    def step(self, action):
        """Applies [acc, steer] for 0.1 s; returns (obs, reward, terminated, truncated, info)."""
        return self._core.step(action)

    def close(self):
        """Stops SUMO; the env cannot be used after it (calling it twice is fine)."""
        self._core.close()

    def render(self):
        return None

    @property
    def unwrapped(self):
        return self

    @property
    def closed(self):
        return self._core.closed

    @property
    def scenario_name(self):
        return self._core.scenario_name

    @property
    def scenario_file(self):
        return self._core.scenario_file

    @property
    def density(self):
        return self._core.density

    @property
    def horizon(self):
        """Env steps before truncation (MetaDrive's horizon)."""
        return self._core.horizon

    @property
    def train_seeds(self):
        """(start, count): the scenario's training seeds [start, start + count)."""
        return self._core.train_seeds

    @property
    def eval_seeds(self):
        """The scenario's evaluation seeds (`lidarad eval` without --seed runs these)."""
        return list(self._core.eval_seeds)

    @property
    def observation_groups(self):
        """[(name, offset, size)] of the flat observation: ego, navigation, lidar."""
        return list(self._core.observation_groups)

    @property
    def ego_pose(self):
        """(x m, y m, heading rad) of the ego's centre after the last step, world frame."""
        return self._core.ego_pose

    @property
    def ego_speed(self):
        """The ego's forward speed after the last step, m/s."""
        return self._core.ego_speed

    @property
    def profile(self):
        """Wall-clock seconds spent inside the C++ step since make(), per part: physics, traffic,
        sensors, task; and steps, the number of steps profiled (cosim::StepProfile)."""
        return self._core.profile

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __repr__(self):
        return f"<LidaradEnv {self.scenario_name} density={self.density:g}>"


def make(scenario, **kwargs):
    """A LidaradEnv on `scenario` (a YAML file, or a name under the repository's scenarios/).

    Keywords (defaults in brackets): density [the scenario's], seed [None], backend ["libsumo"],
    lidar_noise [0], lidar_dropout [0], horizon [the scenario's], gui [False], sumo_binary [None],
    render_mode [None]. Any other keyword is a TypeError.
    """
    return LidaradEnv(scenario, **kwargs)
