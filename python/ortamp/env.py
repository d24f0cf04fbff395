"""`OrtampEnv`: one OR-TAMP environment with Gymnasium's API and meanings.

- `reset(seed=None, options=None) -> (obs, info)`. The episode seed drives every planner of the
  episode (RRT-Connect) and, unless `options["instance"]` gives one, the instance drawn. With
  `seed` given the episode seed is that seed, so `ortamp play --episode-seed SEED` replays the
  episode; later resets without a seed continue the sequence (`_core.next_seed`), and the first
  reset without any seed draws one from the OS. `info["episode_seed"]` says which was used.
  `options={"instance": X}` starts from a given instance: X is an instance dict (the content of
  an instance file, `{"objects": [{"x": .., "y": ..}, ...]}`), the path of an instance file, or
  `{"set": path_of_a_set_file, "index": i}` (for example `bench/instances/n05.json`).
- `step(action) -> (obs, reward, terminated, truncated, info)`; `action` is
  `{"object": int, "continuous": float32[4]}` (base for grasping, base for relocating, place x,
  place y, all in [-1, 1]). `terminated`: the target was grasped; `truncated`: the action count
  reached M_a (= N). `info` holds the failure code ("i".."iv" or None), its cause, the four
  sub-action outcomes, the object's instance id, relocations so far, the C++ step's wall time and
  the structured view (ids, positions_m, base_x_m, actions_taken, max_actions).
- `render()` returns an RGB array (height, width, 3) drawn by MuJoCo through OSMesa with the CLI's
  cameras ("front" or "top").
"""
import json
import os
import secrets

import numpy as np

from . import _core
from .spaces import HAVE_GYMNASIUM, Box, Dict, Discrete

class Closable:
    """close() and the context-manager protocol, as Gymnasium's envs have them."""

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *args):
        self.close()
        return False


if HAVE_GYMNASIUM:  # pragma: no cover - gymnasium is not a Debian package
    import gymnasium

    _EnvBase = gymnasium.Env
else:

    class _EnvBase(Closable):
        """The parts of gymnasium.Env that code written against it relies on."""

        metadata = {}
        render_mode = None
        spec = None
        _np_random = None

        @property
        def np_random(self):
            if self._np_random is None:
                self._np_random = np.random.default_rng()
            return self._np_random

        @property
        def unwrapped(self):
            return self

        def reset(self, *, seed=None, options=None):
            if seed is not None:
                self._np_random = np.random.default_rng(seed)


MAX_SEED = 2**64 - 1


def observation_space(num_objects):
    """The state: target (x, y), then the obstacles by their numbering, each in [-1, 1]."""
    return Box(-1.0, 1.0, shape=(2 * num_objects,), dtype=np.float32)


def action_space(num_objects):
    """The hybrid action: which object (0 = the target) and the four continuous values."""
    return Dict({"object": Discrete(num_objects),
                 "continuous": Box(-1.0, 1.0, shape=(4,), dtype=np.float32)})


def check_seed(seed, what="seed"):
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise _core.OrtampError(f"{what} must be an integer, got {type(seed).__name__}")
    if not 0 <= int(seed) <= MAX_SEED:
        raise _core.OrtampError(f"{what} must be from 0 to 2^64 - 1, got {seed}")
    return int(seed)


def instance_choice(options):
    """(instance_json, set_path, index) for _core.Env.reset from reset's options."""
    if options is None:
        return None, None, 0
    if not isinstance(options, dict):
        raise _core.OrtampError(f"options must be a dict, got {type(options).__name__}")
    unknown = set(options) - {"instance"}
    if unknown:
        raise _core.OrtampError(f"unknown reset option(s) {sorted(unknown)} (known: 'instance')")
    inst = options.get("instance")
    if inst is None:
        return None, None, 0
    if isinstance(inst, (str, os.PathLike)):
        path = os.fspath(inst)
        try:
            with open(path, encoding="utf-8") as f:
                return f.read(), None, 0
        except OSError as e:
            raise _core.OrtampError(f"options['instance']: cannot read {path}: {e.strerror}")
    if isinstance(inst, dict) and "set" in inst:
        extra = set(inst) - {"set", "index"}
        if extra:
            raise _core.OrtampError(f"options['instance']: unknown key(s) {sorted(extra)} beside 'set'")
        index = inst.get("index", 0)
        if isinstance(index, bool) or not isinstance(index, (int, np.integer)):
            raise _core.OrtampError("options['instance']['index'] must be an integer")
        return None, os.fspath(inst["set"]), int(index)
    if isinstance(inst, dict):
        return json.dumps(inst), None, 0
    raise _core.OrtampError("options['instance'] must be an instance dict, an instance file's path "
                            "or {'set': path, 'index': i}, got " + type(inst).__name__)


class OrtampEnv(_EnvBase):
    """One OR-TAMP episode at a time: a Panda on a Husky fetching a target from a shelf."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 1}

    def __init__(self, num_objects=5, scene=None, render_mode="rgb_array", render_view="front",
                 render_width=640, render_height=480):
        if isinstance(num_objects, bool) or not isinstance(num_objects, (int, np.integer)):
            raise _core.OrtampError(f"num_objects must be an integer, got {type(num_objects).__name__}")
        if render_mode not in (None, "rgb_array"):
            raise _core.OrtampError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if render_view not in ("front", "top"):
            raise _core.OrtampError(f"render_view must be 'front' or 'top', got {render_view!r}")
        self._env = _core.Env(int(num_objects), "" if scene is None else os.fspath(scene))
        self.num_objects = int(num_objects)
        self.max_actions = self._env.max_actions
        self.observation_space = observation_space(self.num_objects)
        self.action_space = action_space(self.num_objects)
        self.render_mode = render_mode
        self.render_view = render_view
        self.render_size = (int(render_width), int(render_height))
        self._next_seed = None

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            check_seed(seed)
        super().reset(seed=seed)
        if seed is not None:
            episode_seed = int(seed)
        elif self._next_seed is not None:
            episode_seed = self._next_seed
        else:
            episode_seed = secrets.randbits(64)
        instance_json, set_path, index = instance_choice(options)
        obs, info = self._env.reset(episode_seed, instance_json, set_path, index)
        self._next_seed = _core.next_seed(episode_seed)
        info["episode_seed"] = episode_seed
        return obs, info

    def step(self, action):
        return self._env.step(action)

    def render(self):
        if self.render_mode is None:
            return None
        return self._env.render(self.render_view, *self.render_size)

    def __repr__(self):
        return f"OrtampEnv(num_objects={self.num_objects})"
