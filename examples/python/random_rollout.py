#!/usr/bin/python3
"""Random actions on a scenario through the lidarad binding; prints one line per episode.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/random_rollout.py --scenario mixed --episodes 3
"""

import argparse

import lidarad


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="mixed", help="a YAML file or a name under scenarios/")
    p.add_argument("--density", type=float, default=None, help="traffic density (default: the scenario's)")
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--seed", type=int, default=0, help="episode seeds seed, seed+1, ...")
    args = p.parse_args()

    with lidarad.make(args.scenario, density=args.density) as env:
        env.action_space.seed(args.seed)
        print(f"{env}: observation {env.observation_space.shape} {env.observation_space.dtype}, "
              f"action {env.action_space.shape} in [{env.action_space.low[0]}, {env.action_space.high[0]}]")
        for episode in range(args.episodes):
            obs, info = env.reset(seed=args.seed + episode)
            done, total = False, 0.0
            while not done:
                obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
                total += reward
                done = terminated or truncated
            print(f"seed {info['env_seed']}: {info['termination']:<13} return {total:7.2f}  "
                  f"length {info['episode_length']:4d}  route completion {100 * info['route_completion']:5.1f} %  "
                  f"cost {info['cost']:.0f}")


if __name__ == "__main__":
    main()
