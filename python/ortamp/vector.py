"""`VectorEnv`: n environments stepped together on C++ threads, in Gymnasium's vector layout.

Observations come batched (n, 2N), rewards, terminated and truncated as (n,) arrays, and `infos`
as a dict of arrays with a boolean mask under "_key" per key (Gymnasium 0.29's layout). An env
whose episode ends is reset in the same step (Gymnasium 0.29's autoreset): its row of `obs` is
the new episode's first observation, and its info holds the ended episode's last observation
and info under "final_observation" and "final_info". Seeds follow Gymnasium too: reset(seed=s)
gives env i the seed s + i; a reset episode continues env i's sequence as OrtampEnv.reset()
without a seed does, so env i replays exactly what OrtampEnv(...).reset(seed=s + i) and the same
actions give.
"""
import os
import secrets

import numpy as np

from . import _core
from .env import MAX_SEED, Closable, action_space, check_seed, observation_space
from .spaces import Box, Dict, MultiDiscrete


def merge_infos(infos):
    """A list of per-env info dicts as Gymnasium's vector info: key -> array, '_key' -> mask."""
    n = len(infos)
    merged = {}
    for i, info in enumerate(infos):
        for key, value in info.items():
            if key not in merged:
                if isinstance(value, (bool, np.bool_)):
                    merged[key] = np.zeros(n, dtype=bool)
                elif isinstance(value, (int, np.integer)):
                    merged[key] = np.zeros(n, dtype=np.int64)
                elif isinstance(value, (float, np.floating)):
                    merged[key] = np.zeros(n, dtype=np.float64)
                else:
                    merged[key] = np.full(n, None, dtype=object)
                merged["_" + key] = np.zeros(n, dtype=bool)
            merged[key][i] = value
            merged["_" + key][i] = True
    return merged


class VectorEnv(Closable):
    """n OrtampEnvs stepped in parallel by `workers` C++ threads (default: one per core)."""

    metadata = {"autoreset_mode": "same-step", "render_modes": []}

    def __init__(self, num_envs, num_objects=5, scene=None, workers=None):
        for name, v in (("num_envs", num_envs), ("num_objects", num_objects)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise _core.OrtampError(f"{name} must be an integer, got {type(v).__name__}")
        if workers is None:
            workers = min(int(num_envs), os.cpu_count() or 1)
        self._core = _core.VectorEnv(int(num_envs), int(num_objects),
                                     "" if scene is None else os.fspath(scene), int(workers))
        self.num_envs = int(num_envs)
        self.num_objects = int(num_objects)
        self.workers = self._core.workers
        self.single_observation_space = observation_space(self.num_objects)
        self.single_action_space = action_space(self.num_objects)
        self.observation_space = Box(-1.0, 1.0, shape=(self.num_envs, 2 * self.num_objects),
                                     dtype=np.float32)
        self.action_space = Dict({
            "object": MultiDiscrete([self.num_objects] * self.num_envs),
            "continuous": Box(-1.0, 1.0, shape=(self.num_envs, 4), dtype=np.float32)})

    def reset(self, *, seed=None, options=None):
        if options is not None:
            raise _core.OrtampError("VectorEnv.reset takes no options (its envs draw their "
                                    "instances from their seeds); use OrtampEnv for a given instance")
        if seed is None:
            seeds = [secrets.randbits(64) for _ in range(self.num_envs)]
        elif isinstance(seed, (list, tuple, np.ndarray)):
            if len(seed) != self.num_envs:
                raise _core.OrtampError(f"reset needs {self.num_envs} seeds, got {len(seed)}")
            seeds = [check_seed(s) for s in seed]
        else:
            first = check_seed(seed)
            if first + self.num_envs - 1 > MAX_SEED:
                raise _core.OrtampError("seed + num_envs - 1 must stay below 2^64")
            seeds = [first + i for i in range(self.num_envs)]
        obs, infos = self._core.reset(seeds)
        for info, s in zip(infos, seeds):
            info["episode_seed"] = s
        return obs, merge_infos(infos)

    def step(self, actions):
        obs, rewards, terminated, truncated, infos, finals, reset_infos = self._core.step(actions)
        per_env = []
        for info, final, reset_info in zip(infos, finals, reset_infos):
            if final is None:
                per_env.append(info)
            else:
                reset_info["final_observation"] = final
                reset_info["final_info"] = info
                per_env.append(reset_info)
        return obs, rewards, terminated, truncated, merge_infos(per_env)

    def __repr__(self):
        return f"VectorEnv({self.num_envs}, num_objects={self.num_objects}, workers={self.workers})"
