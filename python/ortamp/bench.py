"""The bench with Python agents: the same runner, instances, seeds and reports as `ortamp bench`.

A Python agent is a class with `act(self, obs) -> {"object": int, "continuous": 4 floats}` (obs
is the float32 state, 2N values) and optionally `reset(self, seed)`, called at the start of every
episode; the bench makes one instance per worker. Its planning time is measured around act() as
for every agent, the Python call and the conversions included. Name it by
`python:PATH.py:CLASS` among the agents; it is registered under the class's `name` attribute, or
its class name.

    python3 -m ortamp.bench --agents python:examples/python/random_agent.py:RandomAgent,vfh_plus \\
        --objects 5 --episodes 50 --out /tmp/bench

or, from Python: `ortamp.bench.run([MyAgent, "vfh_plus"], objects=[5], out="/tmp/bench")`.
Python agents share the GIL, so bench them with jobs = 1 (the default here): with more jobs
their episodes wait for each other and that wait lands in their planning time.
"""
import argparse
import importlib.util
import inspect
import os
import sys

from . import _core


def load_agent_class(spec):
    """The class a 'python:PATH.py:CLASS' spec names."""
    parts = spec.split(":")
    if len(parts) != 3 or parts[0] != "python" or not parts[1] or not parts[2]:
        raise _core.OrtampError(f"'{spec}': a Python agent is given as python:PATH.py:CLASS")
    path, cls_name = parts[1], parts[2]
    if not os.path.isfile(path):
        raise _core.OrtampError(f"'{spec}': no file {path}")
    module_name = "ortamp_agent_" + os.path.splitext(os.path.basename(path))[0]
    loader_spec = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(loader_spec)
    try:
        loader_spec.loader.exec_module(module)
    except Exception as e:  # the user's file: report it in one line
        raise _core.OrtampError(f"'{spec}': importing {path} raised {type(e).__name__}: {e}")
    cls = getattr(module, cls_name, None)
    if not inspect.isclass(cls):
        raise _core.OrtampError(f"'{spec}': {path} defines no class {cls_name}")
    return cls


def agent_name(cls):
    name = getattr(cls, "name", None)
    return name if isinstance(name, str) and name else cls.__name__


def register(cls):
    """Registers a Python agent class with the bench; returns the name it runs under."""
    if not inspect.isclass(cls) or not callable(getattr(cls, "act", None)):
        raise _core.OrtampError(f"{cls!r} is not an agent class (it needs an act(obs) method)")
    from . import _bench

    name = agent_name(cls)
    doc = (inspect.getdoc(cls) or "a Python agent").splitlines()[0]
    _bench.register_agent(name, cls, "Python: " + doc)
    return name


def run(agents, objects=(5, 10, 15), episodes=50, out=None, jobs=1, instances=None, seed=None,
        resume=False, overwrite=False, params=(), models=None, scene=None, plots=True):
    """Runs the bench; `agents` mixes C++ agent names, Python classes and python: specs."""
    from . import _bench

    if out is None:
        raise _core.OrtampError("run() needs out=DIR, the bench's output folder")
    names = []
    for a in agents:
        if inspect.isclass(a):
            names.append(register(a))
        elif isinstance(a, str) and a.startswith("python:"):
            names.append(register(load_agent_class(a)))
        elif isinstance(a, str):
            names.append(a)
        else:
            raise _core.OrtampError(f"an agent is a name, a class or python:PATH:CLASS, got {a!r}")
    _bench.run_bench(names, [int(n) for n in objects], int(episodes), os.fspath(out), int(jobs),
                     "" if instances is None else os.fspath(instances), seed, resume, overwrite,
                     list(params), "" if models is None else os.fspath(models),
                     "" if scene is None else os.fspath(scene), plots)
    return names


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m ortamp.bench",
                                description="ortamp bench with Python agents (python:PATH.py:CLASS)")
    p.add_argument("--agents", required=True,
                   help="comma-separated: C++ agents and python:PATH.py:CLASS")
    p.add_argument("--objects", default="5,10,15", help="comma-separated N (default 5,10,15)")
    p.add_argument("--episodes", type=int, default=50, help="instances per N (default 50)")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--jobs", type=int, default=1, help="episodes in parallel (default 1)")
    p.add_argument("--instances", help="folder of instance sets nNN.json (default: the kept sets)")
    p.add_argument("--seed", type=int, help="fresh instance sets from this seed")
    p.add_argument("--resume", action="store_true")
    p.add_argument("--overwrite", action="store_true")
    p.add_argument("--param", action="append", default=[], help="AGENT.NAME=VALUE, repeatable")
    p.add_argument("--models", help="learned agents' models (default: results/models)")
    p.add_argument("--scene", help="scene configuration JSON")
    p.add_argument("--no-plots", action="store_true")
    args = p.parse_args(argv)
    try:
        objects = [int(v) for v in args.objects.split(",") if v]
    except ValueError:
        print(f"error: --objects must be comma-separated integers, got '{args.objects}'",
              file=sys.stderr)
        return 2
    try:
        run([a for a in args.agents.split(",") if a], objects, args.episodes, args.out, args.jobs,
            args.instances, args.seed, args.resume, args.overwrite, args.param, args.models,
            args.scene, not args.no_plots)
    except _core.OrtampError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {args.out}/{{table1.md,table2.md,episodes.csv,summary.json}}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
