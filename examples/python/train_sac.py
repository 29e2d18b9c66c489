#!/usr/bin/python3
"""A small SAC (PyTorch) trained through the lidarad binding (docs/python.md, "Training example").

    PYTHONPATH=build/python /usr/bin/python3 examples/python/train_sac.py \
        --scenario scenarios/straight.yaml --density 0 --steps 30000 --out runs/py_sac

Needs Debian's python3-torch (not a CI dependency). The recipe is lidarad's CPU SAC as it was
before session 24 (configs/cpu/sac.yaml then; it has used gamma 0.95 since, --gamma 0.95 here):
two hidden layers of 256, Adam 3e-4, batch 256, gamma 0.99 (--gamma), tau 0.005,
5,000 uniform-random warm-up steps, one update per env step, automatic temperature started at
alpha = 0.02 with target entropy -2. Every --eval-every env steps (at the next episode end) the
deterministic policy (tanh of the mean) drives the scenario's first --eval-episodes evaluation
seeds; each evaluation is one line of OUT/curve.csv and of the output.
"""

import argparse
import csv
import os
import time

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

import lidarad


def mlp(n_in, n_out, hidden):
    return nn.Sequential(nn.Linear(n_in, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(),
                         nn.Linear(hidden, n_out))


class Actor(nn.Module):
    """Tanh-squashed Gaussian policy: obs [B, 259] -> action [B, 2] in (-1, 1), log-prob [B]."""

    def __init__(self, obs_dim, act_dim, hidden, log_std_min=-5.0, log_std_max=2.0):
        super().__init__()
        self.net = mlp(obs_dim, 2 * act_dim, hidden)
        self.log_std_min, self.log_std_max = log_std_min, log_std_max

    def forward(self, obs):
        mean, log_std = self.net(obs).chunk(2, dim=-1)
        log_std = self.log_std_min + 0.5 * (self.log_std_max - self.log_std_min) * (torch.tanh(log_std) + 1.0)
        return mean, log_std

    def sample(self, obs):
        mean, log_std = self(obs)
        std = log_std.exp()
        u = mean + std * torch.randn_like(mean)
        a = torch.tanh(u)
        # log N(u; mean, std) minus the log-determinant of tanh's Jacobian
        log_prob = (-0.5 * ((u - mean) / std) ** 2 - log_std - 0.5 * np.log(2 * np.pi)).sum(-1)
        log_prob = log_prob - (2.0 * (np.log(2.0) - u - F.softplus(-2.0 * u))).sum(-1)
        return a, log_prob

    def mode(self, obs):
        return torch.tanh(self(obs)[0])


class Replay:
    """FIFO transitions: obs/next_obs [N, 259] float32, act [N, 2], rew [N], done [N] (terminated only)."""

    def __init__(self, capacity, obs_dim, act_dim, rng):
        self.obs = np.zeros((capacity, obs_dim), np.float32)
        self.next_obs = np.zeros((capacity, obs_dim), np.float32)
        self.act = np.zeros((capacity, act_dim), np.float32)
        self.rew = np.zeros(capacity, np.float32)
        self.done = np.zeros(capacity, np.float32)
        self.capacity, self.size, self.pos, self.rng = capacity, 0, 0, rng

    def add(self, o, a, r, o2, d):
        i = self.pos
        self.obs[i], self.act[i], self.rew[i], self.next_obs[i], self.done[i] = o, a, r, o2, d
        self.pos = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, n):
        idx = self.rng.integers(0, self.size, size=n)
        return tuple(torch.from_numpy(x[idx]) for x in (self.obs, self.act, self.rew, self.next_obs, self.done))


def evaluate(env, actor, seeds):
    """Deterministic policy on `seeds`: mean return, success rate, route completion, length."""
    returns, successes, completions, lengths = [], [], [], []
    for s in seeds:
        obs, _ = env.reset(seed=int(s))
        total, done, info, n = 0.0, False, {}, 0
        while not done:
            with torch.no_grad():
                a = actor.mode(torch.from_numpy(obs)[None])[0].numpy()
            obs, r, terminated, truncated, info = env.step(a)
            total += r
            n += 1
            done = terminated or truncated
        returns.append(total)
        successes.append(float(info["arrive_dest"]))
        completions.append(info["route_completion"])
        lengths.append(n)
    return float(np.mean(returns)), float(np.mean(successes)), float(np.mean(completions)), float(np.mean(lengths))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="straight")
    p.add_argument("--density", type=float, default=0.0)
    p.add_argument("--steps", type=int, default=30000, help="env steps to train for")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--eval-every", type=int, default=2500, help="env steps between evaluations")
    p.add_argument("--eval-episodes", type=int, default=5)
    p.add_argument("--warmup", type=int, default=5000, help="uniform-random steps before the first update")
    p.add_argument("--hidden", type=int, default=256)
    p.add_argument("--batch", type=int, default=256)
    p.add_argument("--init-alpha", type=float, default=0.02)
    p.add_argument("--gamma", type=float, default=0.99, help="discount per env step (lidarad's recipe: 0.95 since session 24)")
    p.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    p.add_argument("--out", default="", help="folder for curve.csv and actor.pt ('' = none)")
    args = p.parse_args()

    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    env = lidarad.make(args.scenario, density=args.density, seed=args.seed)
    env.action_space.seed(args.seed)
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    start, count = env.train_seeds
    eval_seeds = env.eval_seeds[:args.eval_episodes]

    actor = Actor(obs_dim, act_dim, args.hidden)
    q1, q2 = mlp(obs_dim + act_dim, 1, args.hidden), mlp(obs_dim + act_dim, 1, args.hidden)
    q1_t, q2_t = mlp(obs_dim + act_dim, 1, args.hidden), mlp(obs_dim + act_dim, 1, args.hidden)
    q1_t.load_state_dict(q1.state_dict())
    q2_t.load_state_dict(q2.state_dict())
    log_alpha = torch.tensor(np.log(args.init_alpha), dtype=torch.float32, requires_grad=True)
    target_entropy = -float(act_dim)
    actor_opt = torch.optim.Adam(actor.parameters(), lr=3e-4)
    q_opt = torch.optim.Adam(list(q1.parameters()) + list(q2.parameters()), lr=3e-4)
    alpha_opt = torch.optim.Adam([log_alpha], lr=3e-4)
    gamma, tau = args.gamma, 0.005
    replay = Replay(args.steps, obs_dim, act_dim, rng)

    curve = []
    if args.out:
        os.makedirs(args.out, exist_ok=True)
    print("env_steps,episodes,eval_return,eval_success,eval_route_completion,eval_length,alpha,wall_s", flush=True)
    t0 = time.time()
    obs, _ = env.reset(seed=start + int(rng.integers(count)))
    episodes, next_eval = 0, args.eval_every
    for step in range(1, args.steps + 1):
        if step <= args.warmup:
            a = env.action_space.sample()
        else:
            with torch.no_grad():
                a = actor.sample(torch.from_numpy(obs)[None])[0][0].numpy()
        obs2, r, terminated, truncated, info = env.step(a)
        replay.add(obs, a, r, obs2, float(terminated))
        obs = obs2

        if step > args.warmup:
            o, act, rew, o2, done = replay.sample(args.batch)
            alpha = log_alpha.exp().detach()
            with torch.no_grad():
                a2, logp2 = actor.sample(o2)
                x2 = torch.cat([o2, a2], -1)
                q_next = torch.min(q1_t(x2), q2_t(x2)).squeeze(-1) - alpha * logp2
                target = rew + gamma * (1.0 - done) * q_next
            x = torch.cat([o, act], -1)
            q_loss = F.mse_loss(q1(x).squeeze(-1), target) + F.mse_loss(q2(x).squeeze(-1), target)
            q_opt.zero_grad()
            q_loss.backward()
            q_opt.step()

            a_new, logp = actor.sample(o)
            x_new = torch.cat([o, a_new], -1)
            actor_loss = (alpha * logp - torch.min(q1(x_new), q2(x_new)).squeeze(-1)).mean()
            actor_opt.zero_grad()
            actor_loss.backward()
            actor_opt.step()

            alpha_loss = -(log_alpha * (logp.detach() + target_entropy)).mean()
            alpha_opt.zero_grad()
            alpha_loss.backward()
            alpha_opt.step()

            with torch.no_grad():
                for net, tgt in ((q1, q1_t), (q2, q2_t)):
                    for w, wt in zip(net.parameters(), tgt.parameters()):
                        wt.mul_(1.0 - tau).add_(tau * w)

        if terminated or truncated:
            episodes += 1
            if step >= next_eval or step == args.steps:
                ret, sr, rc, length = evaluate(env, actor, eval_seeds)
                row = (step, episodes, ret, sr, rc, length, float(log_alpha.exp()), time.time() - t0)
                curve.append(row)
                print("%d,%d,%.2f,%.2f,%.3f,%.1f,%.4f,%.0f" % row, flush=True)
                while next_eval <= step:
                    next_eval += args.eval_every
            obs, _ = env.reset(seed=start + int(rng.integers(count)))

    if not curve or curve[-1][0] < args.steps:
        ret, sr, rc, length = evaluate(env, actor, eval_seeds)
        row = (args.steps, episodes, ret, sr, rc, length, float(log_alpha.exp()), time.time() - t0)
        curve.append(row)
        print("%d,%d,%.2f,%.2f,%.3f,%.1f,%.4f,%.0f" % row, flush=True)
    if args.out:
        with open(os.path.join(args.out, "curve.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["env_steps", "episodes", "eval_return", "eval_success", "eval_route_completion",
                        "eval_length", "alpha", "wall_s"])
            w.writerows(curve)
        torch.save(actor.state_dict(), os.path.join(args.out, "actor.pt"))
    env.close()


if __name__ == "__main__":
    main()
