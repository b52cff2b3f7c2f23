#!/usr/bin/env python3
"""Trains a small communication gate with PyTorch (Debian's python3-torch) against
tacc.ParallelEnv and writes a policy file the C++ agents load (tacc_agent / tacc_channel /
tacc_eval --gate policy:FILE).

An example, not the project's trainer (tacc_trainer runs MOCPO, paper section III-B). This is
REINFORCE with a shared actor: every decision's return is the shared reward to go (the
"conflicts" reward: minus the conflicts of every frame left) minus cost * the bytes its agent put
on the channel at that step, normalised over the iteration; the actor has the C++ gate's shape
(tanh MLP, one logit) so its weights go into a tacc.Policy as they are.

  PYTHONPATH=build/python /usr/bin/python3 trainer/python/examples/train_gate.py \
      --scenario launch/scenarios/sar_10uav_20tasks.json --minutes 3 --out /tmp/gate.pb
  build/bin/tacc_eval --scenario launch/scenarios/sar_10uav_20tasks.json \
      --gate policy:/tmp/gate.pb --seeds 1-10 --out /tmp/gate_eval
"""

import argparse
import pathlib
import time

import numpy as np
import torch

import tacc

ROOT = pathlib.Path(__file__).resolve().parents[3]


class Actor(torch.nn.Module):
    """The C++ gate's network (agent/gate/mlp.hpp): inputs normalised, tanh hidden layers, one
    logit; P(transmit) = sigmoid(logit)."""

    def __init__(self, policy):
        super().__init__()
        self.layers = torch.nn.ModuleList()
        for l in range(policy.layers + 1):
            w, b = policy.weights(l), policy.biases(l)
            layer = torch.nn.Linear(w.shape[1], w.shape[0]).double()
            with torch.no_grad():
                layer.weight.copy_(torch.from_numpy(w))
                layer.bias.copy_(torch.from_numpy(b))
            self.layers.append(layer)
        self.mean = torch.from_numpy(policy.mean())
        self.inv_std = torch.from_numpy(policy.inv_std())

    def forward(self, x):
        x = (x - self.mean) * self.inv_std
        for layer in self.layers[:-1]:
            x = torch.tanh(layer(x))
        return self.layers[-1](x).squeeze(-1)

    def into(self, policy):
        for l, layer in enumerate(self.layers):
            policy.set_layer(l, layer.weight.detach().numpy(), layer.bias.detach().numpy())


def run_episode(env, actor, seed, rng, cost):
    """One sampled episode; returns (observations, actions, returns) of every decision and the
    episode's figures."""
    observations, _ = env.reset(seed=seed)
    obs_rows, act_rows, step_of, agent_bytes, step_rewards = [], [], [], [], []
    step = 0
    while env.agents:
        agents = env.agents
        x = np.stack([observations[a] for a in agents])
        with torch.no_grad():
            p = torch.sigmoid(actor(torch.from_numpy(x))).numpy()
        actions = rng.random(len(agents)) < p
        observations, rewards, _, _, infos = env.step(dict(zip(agents, actions)))
        obs_rows.append(x)
        act_rows.append(actions)
        step_of.extend([step] * len(agents))
        agent_bytes.extend(infos[a]["sent_bytes"] for a in agents)
        step_rewards.append(rewards[env.possible_agents[0]])
        step += 1
    to_go = np.cumsum(np.array(step_rewards)[::-1])[::-1]
    returns = to_go[np.array(step_of)] - cost * np.array(agent_bytes, dtype=float)
    return np.concatenate(obs_rows), np.concatenate(act_rows), returns, env.episode_figures()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(ROOT / "launch/scenarios/sar_10uav_20tasks.json"))
    parser.add_argument("--out", required=True, help="the policy file to write")
    parser.add_argument("--minutes", type=float, default=3.0, help="training time")
    parser.add_argument("--episodes", type=int, default=4, help="episodes per iteration")
    parser.add_argument("--hidden", type=int, default=32)
    parser.add_argument("--layers", type=int, default=2)
    parser.add_argument("--lr", type=float, default=3e-3)
    parser.add_argument("--cost", type=float, default=0.002, help="per byte sent")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    env = tacc.ParallelEnv(args.scenario, reward="conflicts")
    policy = tacc.Policy.initial(hidden=args.hidden, layers=args.layers, seed=args.seed)
    # Normalisation from the observations of a few episodes under the initial gate.
    actor = Actor(policy)
    seen = np.concatenate([run_episode(env, actor, 10_000 + k, rng, 0.0)[0] for k in range(2)])
    policy.set_normalization(seen.mean(axis=0), np.maximum(seen.var(axis=0), 1e-4), len(seen))
    actor = Actor(policy)
    optimiser = torch.optim.Adam(actor.parameters(), lr=args.lr)

    deadline = time.monotonic() + 60 * args.minutes
    iteration = 0
    while time.monotonic() < deadline:
        batch = [run_episode(env, actor, 1_000_000 + iteration * args.episodes + e, rng, args.cost)
                 for e in range(args.episodes)]
        x = torch.from_numpy(np.concatenate([b[0] for b in batch]))
        a = torch.from_numpy(np.concatenate([b[1] for b in batch]).astype(np.float64))
        g = np.concatenate([b[2] for b in batch])
        adv = torch.from_numpy((g - g.mean()) / (g.std() + 1e-8))
        log_p = -torch.nn.functional.binary_cross_entropy_with_logits(actor(x), a,
                                                                        reduction="none")
        loss = -(log_p * adv).mean()
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        figures = [b[3] for b in batch]
        if iteration % 10 == 0:
            print(f"iteration {iteration:3d}: decisions {len(g):5d}  "
                  f"P(transmit) {torch.sigmoid(actor(x)).mean().item():.3f}  "
                  f"conflict ratio {np.mean([f['conflict_ratio'] for f in figures]):.3f}  "
                  f"bytes/frame {np.mean([f['bytes_per_frame'] for f in figures]):7.1f}  "
                  f"converged {sum(f['converged'] for f in figures)}/{len(figures)}", flush=True)
        iteration += 1

    actor.into(policy)
    policy.save(args.out, version=iteration, trained_by="trainer/python/examples/train_gate.py")
    print(f"wrote {args.out} ({iteration} iterations); checked by the C++ policy reader")


if __name__ == "__main__":
    main()
