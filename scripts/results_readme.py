#!/usr/bin/python3
"""Writes RESULTS/README.md from scripts/results_readme.template.md: the prose is the template's,
written by hand; the numbers come from the data files scripts/reproduce.sh wrote under RESULTS.

  /usr/bin/python3 scripts/results_readme.py results

A placeholder is {{KIND.ARG...}}, its arguments split at dots (N is 5, 10 or 15; NN is n05, n10
or n15). The kinds, by the file they read under RESULTS:
  bench/summary.json: table1.AGENT (Table 1's nine cells), table2.AGENT (Table 2's three),
    kept.AGENT.N and on_certified.AGENT.N (success on all and on the certified instances),
    bench.episodes, bench.jobs, bench.minutes (its wall time)
  generalisation/bench/summary.json: held_out.AGENT.N, held_out.episodes
  instances/nNN.json: certified.N ("K of M"); DIR/n05.json: seed.DIR
  timing/run1..3/summary.json: timing.AGENT.N (the median of the runs' median planning times of
    a successful episode, ms), timing_ratio.N (vfh_plus's over hybrid_sac's)
  models/AGENT/NN/: model.AGENT.NN.command (command.txt), .train_time (the last "trained ..."
    line of train.log), .steps, .episodes, .success (the last 100 episodes of train_log.csv)
  python/python_bench.json: python.overhead, python.cpp_step, python.speedup.ENVS
  bench_micro.json: micro.RUN (the median time of a run), micro.RUN.COUNTER
  calibration/scene_calibration.json: calibration.nominal, calibration.best (board share)
  reproduce_timing.json: reproduce.minutes (the last run's total, its training stages left out)

A placeholder that is unknown or that the data cannot fill stops the script with one line naming
it and the file, exit status 1, README.md left as it was; so does a relative link, ](path), to a
file missing under RESULTS. The page is written to a temporary file, then renamed.
"""
import inspect
import json
import os
import re
import statistics
import sys

TEMPLATE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results_readme.template.md")
NS = ("5", "10", "15")
BENCH, HELD_OUT = "bench/summary.json", "generalisation/bench/summary.json"
root = sys.argv[1] if len(sys.argv) > 1 else "results"
_cache, _last = {}, [""]


class Missing(Exception):
    """The data cannot fill a placeholder: (file relative to root, why)."""


class Unknown(Exception):
    """The template names a placeholder this script does not know."""


def load(rel):
    """RESULTS/rel: parsed if JSON, else its text."""
    _last[0] = rel
    if rel not in _cache:
        try:
            with open(os.path.join(root, rel)) as f:
                _cache[rel] = json.load(f) if rel.endswith(".json") else f.read()
        except OSError as e:
            raise Missing(rel, e.strerror.lower())
        except ValueError as e:
            raise Missing(rel, f"not JSON ({e})")
    return _cache[rel]


def field(rel, *keys):
    v = load(rel)
    for k in keys:
        if not isinstance(v, dict) or v.get(k) is None:
            raise Missing(rel, "no field " + ".".join(keys))
        v = v[k]
    return v


def pick(choices, what):
    if what not in choices:
        raise Unknown()
    return choices[what]()


def pct(rel, agent, n, key="success_rate", digits=0):
    return f"{100 * field(rel, 'agents', agent, n, key):.{digits}f} %"


def mean_std(agent, n, key):
    """The bench's own format, "1.14 (0.35)"; "–" where no episode counts (no success)."""
    if key != "attempts_paper" and field(BENCH, "agents", agent, n, "successes") == 0:
        return "–"
    mean, std = (field(BENCH, "agents", agent, n, key, k) for k in ("mean", "std"))
    return f"{mean:.2f} ({std:.2f})"


def table1(agent):
    cells = [f"{100 * field(BENCH, 'agents', agent, n, 'success_rate'):.0f}" for n in NS]
    keys = ("planning_time_ms", "attempts_paper")
    return " | ".join(cells + [mean_std(agent, n, k) for k in keys for n in NS])


def episodes(rel):
    by_agent = field(rel, "agents")
    counts = {field(rel, "agents", a, n, "episodes") for a in by_agent for n in by_agent[a]}
    if len(counts) != 1:
        raise Missing(rel, f"episode counts differ: {sorted(counts)}")
    return str(counts.pop())


def certified(n):
    rel = f"instances/n{n.zfill(2)}.json"
    status = [i.get("certificate", {}).get("status") for i in field(rel, "instances")]
    return f"{status.count('certified')} of {len(status)}"


def timing_ms(agent, n):
    return statistics.median(field(f"timing/run{r}/summary.json", "agents", agent, n,
                                   "planning_time_ms", "median") for r in (1, 2, 3))


def model(agent, nn, what):
    d = f"models/{agent}/{nn}"
    if what == "command":
        return load(f"{d}/command.txt").strip()
    if what == "train_time":
        done = [ln for ln in load(f"{d}/train.log").splitlines() if ln.startswith("trained ")]
        m = re.search(r", (\d+(?:\.\d+)?) s;", done[-1]) if done else None
        if not m:
            raise Missing(f"{d}/train.log", 'no "trained ..., S s;" line')
        return f"{float(m.group(1)):.0f} s ({float(m.group(1)) / 60:.0f} min)"
    header, *lines = load(f"{d}/train_log.csv").splitlines() or [""]
    if not lines:
        raise Missing(f"{d}/train_log.csv", "no episode logged")
    rows = [dict(zip(header.split(","), line.split(","))) for line in lines[-100:]]
    success = lambda: 100 * sum(int(r["success"]) for r in rows) / len(rows)  # noqa: E731
    return pick({"steps": lambda: rows[-1]["step"], "episodes": lambda: rows[-1]["episode"],
                 "success": lambda: f"{success():.0f} %"}, what)


def micro(run, counter=None):
    runs = [b for b in field("bench_micro.json", "benchmarks")
            if b.get("run_name") == run and b.get("aggregate_name") == "median"]
    if not runs or (counter or "real_time") not in runs[0]:
        raise Missing("bench_micro.json", f"no median of {run} {counter or 'real_time'}")
    b = runs[0]
    return f"{b[counter]:.3g}" if counter else f"{b['real_time']:.3g} {b['time_unit']}"


def python(what, envs=None):
    p = "python/python_bench.json"
    if envs is not None:
        return pick({"speedup": lambda: f"{field(p, 'vector', envs, 'speedup'):.2f}x"}, what)
    return pick({"overhead": lambda: f"{field(p, 'step_overhead_us_median'):.1f} µs",
                 "cpp_step": lambda: f"{field(p, 'cpp_step_us_median'):.0f} µs"}, what)


def calibration(what):
    key = pick({"nominal": lambda: "from_nominal_share", "best": lambda: "from_best_base_share"},
               what)
    return f"{100 * field('calibration/scene_calibration.json', 'reach', key):.1f} %"


def reproduce(what):
    """The last run of scripts/reproduce.sh, in minutes, its training stages left out."""
    rel = "reproduce_timing.json"
    training = sum(s for k, s in field(rel, "stages_s").items() if k.startswith("training"))
    return pick({"minutes": lambda: f"{(field(rel, 'total_s') - training) / 60:.0f}"}, what)


KINDS = {
    "table1": table1,
    "table2": lambda agent: " | ".join(mean_std(agent, n, "relocated") for n in NS),
    "bench": lambda what: pick({"episodes": lambda: episodes(BENCH),
                                "jobs": lambda: str(field(BENCH, "jobs")),
                                "minutes": lambda: f"{field(BENCH, 'wall_seconds') / 60:.0f}"},
                               what),
    "kept": lambda agent, n: pct(BENCH, agent, n),
    "on_certified": lambda agent, n: pct(BENCH, agent, n, "success_rate_certified"),
    "certified": certified,
    "seed": lambda folder: str(field(f"{folder}/n05.json", "seed")),
    "held_out": lambda agent, n=None: (pick({"episodes": lambda: episodes(HELD_OUT)}, agent)
                                       if n is None else pct(HELD_OUT, agent, n, digits=1)),
    "timing": lambda agent, n: f"{timing_ms(agent, n):.3g}",
    "timing_ratio": lambda n: f"{timing_ms('vfh_plus', n) / timing_ms('hybrid_sac', n):.0f}x",
    "model": model,
    "python": python, "micro": micro, "calibration": calibration, "reproduce": reproduce,
}


def fill(match):
    name = match.group(1)
    kind, *args = name.split(".")
    where = "results_readme.py: cannot fill {{" + name + "}}: "
    try:
        if kind not in KINDS:
            raise Unknown()
        try:
            inspect.signature(KINDS[kind]).bind(*args)
        except TypeError:
            raise Unknown()
        return KINDS[kind](*args)
    except Missing as e:
        sys.exit(where + f"{os.path.join(root, e.args[0])}: {e.args[1]}")
    except Unknown:
        sys.exit(f"results_readme.py: unknown placeholder {{{{{name}}}}} in {TEMPLATE}")
    except Exception as e:  # data of an unexpected shape: still one line, naming the file
        sys.exit(where + f"{os.path.join(root, _last[0])}: {type(e).__name__}: {e}")


def main():
    try:
        with open(TEMPLATE) as f:
            template = f.read()
    except OSError as e:
        sys.exit(f"results_readme.py: {TEMPLATE}: {e.strerror.lower()}")
    page = re.sub(r"\{\{([^{}]+)\}\}", fill, template)
    for link in re.findall(r"\]\(([^)#\s]+)\)", template):
        path = os.path.join(root, link)
        if "://" not in link and not link.startswith("../") and not os.path.exists(path):
            sys.exit(f"results_readme.py: the template links to {path}, which is missing")
    tmp = os.path.join(root, "README.md.tmp")
    with open(tmp, "w") as f:
        f.write(page)
    os.replace(tmp, os.path.join(root, "README.md"))


if __name__ == "__main__":
    main()
