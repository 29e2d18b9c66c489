"""Observation and action spaces: gymnasium.spaces.Box when gymnasium is importable, else Box below.

Both have the attributes Gymnasium's Box has and the env uses: shape, low, high, dtype, sample(),
contains(x) (and `x in space`), seed(seed).
"""

import numpy as np

try:
    import gymnasium
except ImportError:  # gymnasium is optional (Debian 12 has no package for it)
    gymnasium = None


class Box:
    """A box [low, high]^shape of dtype values (the subset of gymnasium.spaces.Box lidarad uses).

    low, high: scalars or arrays of `shape`; dtype: a numpy float dtype. sample() draws uniformly
    from the space's own generator (seed it with seed(seed)).
    """

    def __init__(self, low, high, shape, dtype=np.float32, seed=None):
        self.dtype = np.dtype(dtype)
        self.shape = tuple(int(n) for n in shape)
        self.low = np.full(self.shape, low, dtype=self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype)
        if not np.all(self.low <= self.high):
            raise ValueError("Box: low must be <= high in every component")
        self._np_random = np.random.default_rng(seed)

    @property
    def np_random(self):
        return self._np_random

    def seed(self, seed=None):
        """Reseeds sample()'s generator; returns [seed] (Gymnasium's convention)."""
        self._np_random = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        """A uniform draw in [low, high] of `dtype`."""
        x = self._np_random.uniform(self.low, self.high, size=self.shape)
        return np.clip(x.astype(self.dtype), self.low, self.high)

    def contains(self, x):
        """True when `x` has this shape and dtype kind and lies within [low, high]."""
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (TypeError, ValueError):
                return False
        return (x.shape == self.shape and np.can_cast(x.dtype, self.dtype)
                and bool(np.all(x >= self.low)) and bool(np.all(x <= self.high)))

    def __contains__(self, x):
        return self.contains(x)

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

    def __eq__(self, other):
        return (isinstance(other, Box) and self.shape == other.shape and self.dtype == other.dtype
                and np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))


def box(low, high, shape, dtype=np.float32):
    """gymnasium.spaces.Box(low, high, shape, dtype) if gymnasium is importable, else our Box."""
    if gymnasium is not None:
        return gymnasium.spaces.Box(low=low, high=high, shape=shape, dtype=dtype)
    return Box(low, high, shape, dtype)
