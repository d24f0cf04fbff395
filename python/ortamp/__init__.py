"""ORTAMP-Bench's environment in Python, with Gymnasium's conventions.

    import ortamp
    env = ortamp.OrtampEnv(num_objects=5)
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

`ortamp.VectorEnv(n, num_objects=N)` steps n of them on C++ threads; `ortamp.bench` runs the
bench with Python agents beside the C++ ones. Bad input raises `ortamp.OrtampError` (a
ValueError) with the C++ message.
"""
from ._core import OrtampError
from .env import OrtampEnv
from .spaces import HAVE_GYMNASIUM
from .vector import VectorEnv

__all__ = ["OrtampEnv", "VectorEnv", "OrtampError", "HAVE_GYMNASIUM"]

if HAVE_GYMNASIUM:  # pragma: no cover - gymnasium is not a Debian package
    import gymnasium

    if "ortamp/Ortamp-v0" not in gymnasium.registry:
        gymnasium.register(id="ortamp/Ortamp-v0", entry_point="ortamp.env:OrtampEnv")
