"""Several envs at once, one process each (libsumo allows one simulation per process).

Scripts that use it must guard their entry point with `if __name__ == "__main__":` (the workers
are started with multiprocessing's "spawn" method, which imports the main module again).
"""

import multiprocessing
import traceback

import numpy as np

from .spaces import box


def _worker(conn, scenario, kwargs):
    from .env import make

    env = None
    try:
        env = make(scenario, **kwargs)
        conn.send(("ok", (env.observation_space.shape[0],)))
        while True:
            cmd, arg = conn.recv()
            if cmd == "close":
                break
            try:
                if cmd == "reset":
                    result = env.reset(seed=arg)
                elif cmd == "step":
                    obs, reward, terminated, truncated, info = env.step(arg)
                    if terminated or truncated:
                        # autoreset: the episode's last observation and info go into the info of
                        # the next episode's first observation (Gymnasium 0.29's vector envs)
                        final_obs, final_info = obs, info
                        obs, info = env.reset()
                        info = dict(info, final_observation=final_obs, final_info=final_info)
                    result = (obs, reward, terminated, truncated, info)
                else:
                    raise ValueError(f"unknown command {cmd!r}")
                conn.send(("ok", result))
            except Exception as e:  # reported to the caller, the worker lives on
                conn.send(("error", (type(e).__name__, str(e))))
    except Exception as e:
        conn.send(("error", (type(e).__name__, f"{e}\n{traceback.format_exc()}")))
    finally:
        if env is not None:
            env.close()
        conn.close()


_ERRORS = {"ValueError": ValueError, "TypeError": TypeError, "RuntimeError": RuntimeError,
           "FileNotFoundError": FileNotFoundError, "InputError": ValueError}


class SubprocVectorEnv:
    """`num_envs` envs made by lidarad.make(scenario, **kwargs), each in its own process.

    reset(seed=S) seeds env i with S + i; step(actions [num_envs, 2]) steps all of them in
    parallel and resets an env whose episode ended (its info then holds "final_observation" and
    "final_info"). Returns stacked arrays: obs [num_envs, 259] float32, rewards [num_envs]
    float64, terminated / truncated [num_envs] bool, and a tuple of info dicts.
    """

    def __init__(self, num_envs, scenario, **kwargs):
        if not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer; got {num_envs!r}")
        if "seed" in kwargs:
            raise TypeError("SubprocVectorEnv: pass the seed to reset(seed=S) (env i gets S + i)")
        self.num_envs = num_envs
        ctx = multiprocessing.get_context("spawn")
        self._conns, self._procs = [], []
        for _ in range(num_envs):
            parent, child = ctx.Pipe()
            p = ctx.Process(target=_worker, args=(child, scenario, kwargs), daemon=True)
            p.start()
            child.close()
            self._conns.append(parent)
            self._procs.append(p)
        self._closed = False
        try:
            dims = self._receive_all()
        except Exception:
            self.close()
            raise
        n = dims[0][0]
        self.single_observation_space = box(0.0, 1.0, (n,), np.float32)
        self.single_action_space = box(-1.0, 1.0, (2,), np.float32)
        self.observation_space = box(0.0, 1.0, (num_envs, n), np.float32)
        self.action_space = box(-1.0, 1.0, (num_envs, 2), np.float32)

    def _receive_all(self):
        # every worker's reply is read before the first error is raised (none is left in a pipe)
        replies = [c.recv() for c in self._conns]
        for status, payload in replies:
            if status == "error":
                kind, message = payload
                raise _ERRORS.get(kind, RuntimeError)(message)
        return [payload for _, payload in replies]

    def _check_open(self):
        if self._closed:
            raise RuntimeError("the vector env is closed")

    def reset(self, *, seed=None, options=None):
        """Resets every env; returns (obs [num_envs, 259], tuple of infos)."""
        self._check_open()
        if options:
            raise ValueError(f"reset(): unknown options {sorted(options)}")
        for i, c in enumerate(self._conns):
            c.send(("reset", None if seed is None else int(seed) + i))
        results = self._receive_all()
        return np.stack([r[0] for r in results]), tuple(r[1] for r in results)

    def step(self, actions):
        """Steps every env with its row of `actions` ([num_envs, 2])."""
        self._check_open()
        actions = np.asarray(actions, dtype=np.float64)
        if actions.shape != (self.num_envs, 2):
            raise ValueError(f"actions must have shape ({self.num_envs}, 2); got {actions.shape}")
        for c, a in zip(self._conns, actions):
            c.send(("step", a))
        results = self._receive_all()
        obs = np.stack([r[0] for r in results])
        rewards = np.array([r[1] for r in results], dtype=np.float64)
        terminated = np.array([r[2] for r in results], dtype=bool)
        truncated = np.array([r[3] for r in results], dtype=bool)
        return obs, rewards, terminated, truncated, tuple(r[4] for r in results)

    def close(self):
        """Stops every worker (and its SUMO); calling it twice is fine."""
        if self._closed:
            return
        self._closed = True
        for c in self._conns:
            try:
                c.send(("close", None))
            except (BrokenPipeError, OSError):
                pass
        for p in self._procs:
            p.join(timeout=30)
            if p.is_alive():
                p.terminate()
        for c in self._conns:
            c.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __del__(self):
        if not getattr(self, "_closed", True):
            self.close()
