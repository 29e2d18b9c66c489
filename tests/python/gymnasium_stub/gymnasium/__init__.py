"""A stand-in for the gymnasium package (test_gymnasium_branch.py): just the names lidarad uses,
to check that lidarad subclasses gymnasium.Env and builds gymnasium.spaces.Box when it can."""

from . import spaces


class Env:
    spec = None
    metadata = {"render_modes": []}
    render_mode = None
