#!/usr/bin/python3
"""Env steps per second through the Python binding, measured as build/bench/bench_env measures
them in C++: per repeat, N steps with the IDM+MOBIL driver (episodes from seed 1000 + 100 r) and
N steps with uniform random actions (from seed 5000 + 100 r); reset time excluded from the rates.
Run by bench/bench_python_env.sh beside bench_env; prints "python <policy> <rate> steps/s" lines.
"""

import argparse
import time

import numpy as np

import lidarad


def inside_step(env):
    p = env.profile
    return p["physics"] + p["traffic"] + p["sensors"] + p["task"]


def run(env, policy, steps, seed0, rng):
    """Env steps/s of `policy` (None: uniform random actions) and the share of that wall-clock
    time spent inside the C++ DrivingEnv::step (the rest: the binding, the policy, the loop)."""
    done_steps, step_time, seed, inside = 0, 0.0, seed0, 0.0
    while done_steps < steps:
        obs, _ = env.reset(seed=seed)
        seed += 1
        t0, c0 = time.perf_counter(), inside_step(env)
        while done_steps < steps:
            action = policy.act(obs) if policy is not None else rng.uniform(-1.0, 1.0, 2)
            obs, _, terminated, truncated, _ = env.step(action)
            done_steps += 1
            if terminated or truncated:
                break
        step_time += time.perf_counter() - t0
        inside += inside_step(env) - c0
    return done_steps / step_time, inside / step_time


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="roundabout_net")
    p.add_argument("--density", type=float, default=0.2)
    p.add_argument("--steps", type=int, default=5000)
    p.add_argument("--repeats", type=int, default=1)
    p.add_argument("--first-repeat", type=int, default=0, help="repeat index r of the first repeat (seeds)")
    args = p.parse_args()
    with lidarad.make(args.scenario, density=args.density) as env:
        idm = lidarad.IdmMobilPolicy(env)
        for r in range(args.first_repeat, args.first_repeat + args.repeats):
            rng = np.random.default_rng(r)
            a, a_in = run(env, idm, args.steps, 1000 + 100 * r, rng)
            b, b_in = run(env, None, args.steps, 5000 + 100 * r, rng)
            print(f"repeat {r}: python idm-mobil {a:.0f} steps/s, python random {b:.0f} steps/s; "
                  f"share of the time inside DrivingEnv::step: idm-mobil {a_in:.3f}, random {b_in:.3f}", flush=True)


if __name__ == "__main__":
    main()
