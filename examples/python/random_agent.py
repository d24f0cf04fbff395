"""A random agent in Python: drives ortamp.OrtampEnv, and runs in the bench beside the C++ agents.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/random_agent.py --objects 5 --episodes 3
    PYTHONPATH=build/python /usr/bin/python3 -m ortamp.bench \\
        --agents python:examples/python/random_agent.py:RandomAgent,random --objects 5 --out /tmp/b
"""
import argparse

import numpy as np

import ortamp


class RandomAgent:
    """Uniform object and continuous values (what the C++ `random` agent does)."""

    name = "python_random"

    def __init__(self):
        self.rng = np.random.default_rng(0)
        self.num_objects = None

    def reset(self, seed):
        self.rng = np.random.default_rng(seed)

    def act(self, obs):
        n = obs.shape[0] // 2  # the state holds (x, y) per object
        return {"object": int(self.rng.integers(n)),
                "continuous": self.rng.uniform(-1.0, 1.0, 4).astype(np.float32)}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--objects", type=int, default=5)
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    env = ortamp.OrtampEnv(num_objects=args.objects)
    agent = RandomAgent()
    obs, info = env.reset(seed=args.seed)
    for episode in range(args.episodes):
        agent.reset(info["episode_seed"])
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(agent.act(obs))
            total += reward
            done = terminated or truncated
        print(f"episode {episode}: {'grasped the target' if terminated else 'truncated'} after "
              f"{info['actions_taken']} actions, return {total:g}, {info['relocated']} relocated")
        obs, info = env.reset()


if __name__ == "__main__":
    main()
