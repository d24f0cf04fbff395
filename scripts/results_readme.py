#!/usr/bin/python3
"""Writes results/README.md from what scripts/reproduce.sh produced (the bench's tables are
copied in, so the page never disagrees with the files next to it)."""
import csv
import json
import os
import statistics
import sys

root = sys.argv[1] if len(sys.argv) > 1 else "results"


def read(rel):
    with open(os.path.join(root, rel)) as f:
        return f.read().strip()


summary = json.load(open(os.path.join(root, "bench", "summary.json")))
rows = []
for agent in ("hybrid_sac", "dore", "vfh_plus", "oracle"):
    for n in ("5", "10", "15"):
        c = summary["agents"].get(agent, {}).get(n)
        if c and c["successes"]:
            p = c["planning_time_ms"]
            rows.append(f"| {agent} | {n} | {c['successes']} | {p['median']:.1f} | {p['p90']:.1f} |")

attempt_rows = []
for agent, by_n in summary["agents"].items():
    for n in sorted(by_n, key=int):
        c = by_n[n]
        p = c.get("attempts_paper")
        paper = f"{p['mean']:.2f} ({p['std']:.2f})" if p else "not recorded"
        attempt_rows.append(f"| {agent} | {n} | {paper} | {c['attempts']['mean']:.2f} "
                            f"({c['attempts']['std']:.2f}) |")

# Certificates of the kept sets, and what the screening rejected (instances.log).
cert_rows = []
log = {}
log_path = os.path.join(root, "instances", "instances.log")
if os.path.exists(log_path):
    for line in open(log_path):
        if "candidates drawn" in line:
            n = line.split("]")[0].split("=")[1].strip()
            log[n] = line.split("]", 1)[1].strip()
for n in ("05", "10", "15"):
    path = os.path.join(root, "instances", f"n{n}.json")
    if not os.path.exists(path):
        continue
    insts = json.load(open(path))["instances"]
    status = [i.get("certificate", {}).get("status", "") for i in insts]
    k = status.count("certified")
    oracle = summary["agents"].get("oracle", {}).get(str(int(n)), {})
    rate = oracle.get("success_rate_certified")
    cert_rows.append(f"| {int(n)} | {len(insts)} | {k} ({100 * k / len(insts):.0f} %) | "
                     f"{status.count('uncertified')} | 0 (rejected at generation) | "
                     f"{'' if rate is None else f'{100 * rate:.0f} %'} | {log.get(str(int(n)), '')} |")
certificates = ("| N | kept | certified | uncertified (unknown) | provably unsolvable | oracle on the certified "
                "| screening (instances.log) |\n|---|---|---|---|---|---|---|\n" +
                "\n".join(cert_rows))

# The micro benchmarks' medians over repetitions, beside the targets of the issues.
micro = {}
for b in json.load(open(os.path.join(root, "bench_micro.json")))["benchmarks"]:
    if b.get("aggregate_name") == "median":
        micro[b["run_name"]] = b


def figure(run, key=None):
    b = micro.get(run)
    if not b:
        return "not run"
    if key:
        return f"{b[key]:.3g}"
    return f"{b['real_time']:.3g} {b['time_unit']}"


def ratio(a, b):
    """How many times run a's time is run b's, as text ("2.6x"), or "not run"."""
    ra, rb = micro.get(a), micro.get(b)
    if not ra or not rb or ra["time_unit"] != rb["time_unit"]:
        return "not run"
    return f"{ra['real_time'] / rb['real_time']:.1f}x"


step = "BM_EnvFullStep/iterations:300"
micro_rows = "\n".join([
    f"| instance generation, N = 15 | {figure('BM_GenerateInstance/15')} | ≤ 1 ms |",
    f"| full MuJoCo collision pass, 15 objects | {figure('BM_CollisionPass')} | ≤ 20 µs |",
    f"| fast collision verdict, 15 objects | {figure('BM_CollisionVerdictFast')} | (same verdict) |",
    f"| 640 × 480 render | {figure('BM_Render640x480/real_time', 'fps')} fps | ≥ 20 fps |",
    f"| IK solve, warm start | {figure('BM_IkWarmStart')} | ≤ 100 µs |",
    f"| full step, four sub-actions: median | {figure(step, 'median_ms')} ms | ≤ 2 ms (goal 1 ms) |",
    f"| full step, four sub-actions: p99 | {figure(step, 'p99_ms')} ms | ≤ 50 ms |",
    f"| collision checks / IK solves per step | {figure(step, 'checks_per_step')} / "
    f"{figure(step, 'ik_per_step')} | |",
    f"| steps per second, random actions, one core | "
    f"{figure('BM_EnvRandomActions/iterations:2000', 'steps_per_s')} | ≥ 400 (goal 1000) |",
    f"| hybrid_sac act, N = 15, argmax / sample | {figure('BM_HybridSacAct/15/1/1')} / "
    f"{figure('BM_HybridSacAct/15/0/1')} | ≤ 50 µs |",
    f"| hybrid_sac act, N = 15, argmax, the actor's forward alone (snap_spot 0) | "
    f"{figure('BM_HybridSacAct/15/1/0')} | |",
    f"| hybrid_sac act, N = 5, argmax / the forward alone | {figure('BM_HybridSacAct/5/1/1')} / "
    f"{figure('BM_HybridSacAct/5/1/0')} | |",
    f"| hybrid_sac spot snapping, N = 15 (added to act for a relocation), circles only / with "
    f"the way-in strips (snap_approach_m 0.095 m) | {figure('BM_NearestClearSpot/0')} / "
    f"{figure('BM_NearestClearSpot/95')} | (within act's 50 µs) |",
    f"| hybrid_sac update (critics, actor, temperatures), N = 5 / 15 | "
    f"{figure('BM_HybridSacUpdate/5')} / {figure('BM_HybridSacUpdate/15')} | |",
    f"| dore act, N = 15, 0.08 m / 0.04 m cells | {figure('BM_DoreAct/15/80/16')} / "
    f"{figure('BM_DoreAct/15/40/16')} | ≤ 1 ms (planning time) |",
])

# The shipped learned models: how each was trained, and where it ended.
paper_steps = {"5": 40000, "10": 60000, "15": 100000}


def training_seconds(d):
    """The wall time a training run reports on its last "trained ..." line of train.log, or None."""
    done = [line for line in open(os.path.join(d, "train.log")) if line.startswith("trained ")]
    return float(done[-1].split(", ")[-1].split(" s")[0]) if done else None


def model_tables(agent):
    """(models table, curves table) of results/models/AGENT/nNN."""
    model_rows, curve_rows = [], []
    for n in ("05", "10", "15"):
        d = os.path.join(root, "models", agent, f"n{n}")
        if not os.path.exists(os.path.join(d, "model.pt")):
            continue
        with open(os.path.join(d, "train_log.csv"), newline="") as f:
            log_rows = list(csv.DictReader(f))
        command = open(os.path.join(d, "command.txt")).read().strip()
        bench = summary["agents"].get(agent, {}).get(str(int(n)), {})
        bench_rate = f"{100 * bench['success_rate']:.0f} %" if bench else "not benched"
        if not log_rows:  # --steps 0: a model of another N, used as it is
            start = json.load(open(os.path.join(d, "train_run.json"))).get("init_from", "?")
            model_rows.append(
                f"| {int(n)} | `{command}` | 0: `{start}` as it is "
                f"({paper_steps[str(int(n))] // 1000} K in the paper) | 0 | – | – | {bench_rate} |")
            curve_rows.append(f"| {int(n)} | none: no training at this N (`{start}` as it is) |")
            continue
        rate100 = 100 * sum(int(r["success"]) for r in log_rows[-100:]) / max(len(log_rows[-100:]), 1)
        rate10 = 100 * sum(int(r["success"]) for r in log_rows[-10:]) / max(len(log_rows[-10:]), 1)
        seconds = training_seconds(d)
        secs = f"{seconds:.0f} s" if seconds is not None else "?"
        model_rows.append(
            f"| {int(n)} | `{command}` | {log_rows[-1]['step']} "
            f"({paper_steps[str(int(n))] // 1000} K in the paper) | {len(log_rows)} | {secs} | "
            f"{rate100:.0f} % / {rate10:.0f} % | {bench_rate} |")
        curve_rows.append(f"| {int(n)} | ![](models/{agent}/n{n}/curves.png) |")
    models = (
        "| N | command | steps | episodes | wall time | training success, last 100 / last 10 "
        "episodes | bench success (kept set) |\n|---|---|---|---|---|---|---|\n" +
        "\n".join(model_rows)) if model_rows else "No shipped models yet."
    curves = ("| N | curves: episode length, episode reward, success rate (last 100 and, "
              "as the paper, last 10 episodes) |\n|---|---|\n" + "\n".join(curve_rows))
    return models, curves


def first_reaching(agent, n, percent):
    """When the training success over the last 100 episodes first reached `percent`: the step, and
    the wall time estimated at the run's mean rate, as text; "never" if it did not."""
    d = os.path.join(root, "models", agent, f"n{n}")
    try:
        with open(os.path.join(d, "train_log.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        seconds = training_seconds(d)
    except OSError:
        return "not trained"
    window = []
    for r in rows:
        window = (window + [int(r["success"])])[-100:]
        if len(window) == 100 and sum(window) >= percent:
            step = int(r["step"])
            if seconds is None:
                return f"step {step // 1000} K"
            minutes = seconds * step / int(rows[-1]["step"]) / 60
            verdict = "within" if minutes <= 15 else "past"
            return (f"step {step // 1000} K, about {minutes:.0f} minutes in at the run's mean rate "
                    f"({verdict} the 15-minute target)")
    return "never"


models_table, curves_table = model_tables("hybrid_sac")
dore_models_table, dore_curves_table = model_tables("dore")


def bench_cell(agent, n, what):
    c = summary["agents"].get(agent, {}).get(n)
    if not c:
        return "–"
    if what == "success":
        return f"{100 * c['success_rate']:.0f} %"
    if not c["successes"]:
        return "–"
    if what == "planning":
        return f"{c['planning_time_ms']['median']:.3g}"
    if what == "attempts":
        p = c.get("attempts_paper")
        return f"{p['mean']:.2f}" if p else "–"
    if what == "relocations":
        r = c.get("relocated")
        return f"{r['mean']:.2f}" if isinstance(r, dict) else "–"
    return "?"


compare_rows = []
for what, label in (("success", "success rate"), ("planning", "planning time, median (ms)"),
                    ("attempts", "action attempts (paper's count)"),
                    ("relocations", "relocations (successful episodes)")):
    for n in ("5", "10", "15"):
        compare_rows.append(f"| {label} | {n} | {bench_cell('dore', n, what)} | "
                            f"{bench_cell('hybrid_sac', n, what)} | {bench_cell('vfh_plus', n, what)} |")
dore_compare = ("| measure | N | dore | hybrid_sac | vfh_plus |\n|---|---|---|---|---|\n" +
                "\n".join(compare_rows))
dore_targets = []
for n in ("5", "10", "15"):
    d = summary["agents"].get("dore", {}).get(n)
    v = summary["agents"].get("vfh_plus", {}).get(n)
    if d and v:
        dore_targets.append(f"N = {n}: {100 * d['success_rate']:.0f} % against vfh_plus's "
                            f"{100 * v['success_rate']:.0f} % "
                            f"({'met' if d['success_rate'] >= v['success_rate'] else 'missed'})")
d15 = summary["agents"].get("dore", {}).get("15")
if d15 and d15["successes"]:
    med = d15["planning_time_ms"]["median"]
    dore_targets.append(f"planning time at N = 15: median {med:.3g} ms "
                        f"({'met' if med <= 1 else 'missed'}, target ≤ 1 ms)")
else:
    dore_targets.append("planning time at N = 15: no successful episode to time")
dore_targets_line = "; ".join(dore_targets) if dore_targets else "not benched"


def verdict(n):
    """Where the grid wins or loses against hybrid SAC at N = n, from the bench's numbers."""
    d = summary["agents"].get("dore", {}).get(n)
    h = summary["agents"].get("hybrid_sac", {}).get(n)
    if not d or not h:
        return None
    parts = []
    ds, hs = 100 * d["success_rate"], 100 * h["success_rate"]
    parts.append(f"success {ds:.0f} % against {hs:.0f} % "
                 f"({'the grid wins' if ds > hs else 'the grid loses' if ds < hs else 'a tie'})")
    if d["successes"] and h["successes"]:
        dp, hp = d["planning_time_ms"]["median"], h["planning_time_ms"]["median"]
        parts.append(f"planning time per successful episode {dp:.3g} ms against {hp:.3g} ms "
                     f"({dp / hp:.0f}x {'slower' if dp > hp else 'faster'}: two convolutional "
                     f"networks per action against one small MLP)")
        dr, hr = d["relocated"]["mean"], h["relocated"]["mean"]
        parts.append(f"relocations {dr:.2f} against {hr:.2f}")
        da, ha = d["attempts_paper"]["mean"], h["attempts_paper"]["mean"]
        parts.append(f"paper's attempts {da:.2f} against {ha:.2f}")
    return f"- N = {n}: " + "; ".join(parts) + "."


dore_verdicts = "\n".join(v for v in (verdict(n) for n in ("5", "10", "15")) if v)
dore_cost_rows = "\n".join(
    f"| {n} | {cells} | {ch} | {figure(f'BM_DoreAct/{n}/{mm}/{ch}')} | "
    f"{figure(f'BM_DoreUpdate/{n}/{mm}/{ch}')} |"
    for mm, cells, ch, ns in (("80", "0.08 m: 4 x 9", "16", ("5", "15")),
                              ("40", "0.04 m: 8 x 18", "16", ("5", "15")),
                              ("80", "0.08 m: 4 x 9", "32", ("15",)))
    for n in ns)

# How the learned agents act at evaluation time (scripts/eval_modes.sh): one row per rule, the
# success on both validation sets and the kept sets, and the total over both validation sets
# (the choice is made on that total).
EVAL_SETS = (("val", "validation, seed 7"), ("val8", "validation, seed 8"), ("kept", "kept sets"))


def rules_table(rows, key_columns, label):
    """A markdown table of success per set and N for each rule (the key columns' values)."""
    cells, totals = {}, {}
    for r in rows:
        rule = tuple(r[k] for k in key_columns)
        cells[(r["set"], rule, r["N"])] = f"{100 * float(r['success_rate']):.0f} %"
        if r["set"] != "kept":
            won, runs = totals.get(rule, (0, 0))
            totals[rule] = (won + int(r["successes"]), runs + int(r["episodes"]))
    header = " | ".join(f"{name} N={n}" if n == "5" else f"N={n}"
                        for _, name in EVAL_SETS for n in ("5", "10", "15"))
    lines = [f"| {' | '.join(key_columns)} | {header} | validation, both sets, all N |",
             "|" + "---|" * (len(key_columns) + 10)]
    for rule in sorted({tuple(r[k] for k in key_columns) for r in rows}):
        won, runs = totals.get(rule, (0, 0))
        lines.append(f"| {label(rule)} | " + " | ".join(
            cells.get((st, rule, n), "") for st, _ in EVAL_SETS for n in ("5", "10", "15")) +
            f" | {won} of {runs} |")
    return "\n".join(lines)


# The curriculum over N (scripts/eval_curriculum.sh): each learned agent's smaller-N models used
# for N = 10 and 15 as they are (hybrid_sac's actor embedded), against the shipped model of that
# N, on both validation sets.
def curriculum_table(agent):
    path = os.path.join(root, "curriculum", "summary.csv")
    if not os.path.exists(path):
        return "Not measured yet."
    with open(path, newline="") as f:
        cr = [r for r in csv.DictReader(f) if r["agent"] == agent]
    sets = (("val", "validation, seed 7"), ("val8", "validation, seed 8"))
    got = {(r["set"], r["source"], r["N"]): r for r in cr}
    how = "embedded" if agent == "hybrid_sac" else "as it is"
    lines = ["| model | " + " | ".join(f"{name} N={n}" if n == "10" else f"N={n}"
                                         for _, name in sets for n in ("10", "15")) +
             " | both sets, N = 10 | both sets, N = 15 |", "|" + "---|" * 7]
    for source in sorted({r["source"] for r in cr}, key=lambda v: (v == "shipped", v)):
        label = ("the shipped model of that N" if source == "shipped"
                 else f"the shipped N = {int(source[1:])} model, {how} (`--steps 0 --init-from`)")
        cells, totals = [], []
        for st, _ in sets:
            for n in ("10", "15"):
                r = got.get((st, source, n))
                cells.append(f"{100 * float(r['success_rate']):.0f} %" if r else "")
        for n in ("10", "15"):
            rs = [got[(st, source, n)] for st, _ in sets if (st, source, n) in got]
            totals.append(f"{sum(int(r['successes']) for r in rs)} of "
                          f"{sum(int(r['episodes']) for r in rs)}" if rs else "")
        lines.append(f"| {label} | " + " | ".join(cells + totals) + " |")
    return "\n".join(lines)


eval_table = "Not measured yet."
eval_path = os.path.join(root, "eval_mode", "summary.csv")
if os.path.exists(eval_path):
    with open(eval_path, newline="") as f:
        er = list(csv.DictReader(f))
    names = {"0": "0: sample", "1": "1: argmax",
             "2": "2: argmax, sample again after an unchanged state",
             "3": "3: argmax, the next best object in a state met earlier in the episode"}
    eval_table = rules_table(er, ("eval_mode",), lambda rule: names.get(rule[0], rule[0]))
def number(v):
    """A parameter's value as the files give it (0.11, 1), or "?" when the bench did not record it."""
    return f"{v:g}" if isinstance(v, (int, float)) else "?"


# How DORE acts at evaluation time (also scripts/eval_modes.sh).
dore_act_paragraph = "How DORE acts at evaluation time: not measured yet."
dore_rules_path = os.path.join(root, "eval_mode", "dore_summary.csv")
if os.path.exists(dore_rules_path):
    with open(dore_rules_path, newline="") as f:
        dr = list(csv.DictReader(f))
    dparams = summary.get("params", {}).get("dore", {})
    lines = ["**How DORE acts at evaluation time** (`scripts/eval_modes.sh`, the shipped models, the "
             "same validation and kept sets as hybrid SAC's table below; the rules are chosen on the "
             "total over both validation sets). `mask_revisits` 0 masks a "
             "failed choice until the state changes; 1 masks every choice made in a state met "
             "earlier in the episode, so a cycle of relocations is not followed round again. "
             "`corridor_m` keeps placement cells out of the target's way in (in front of it, within "
             "that distance of its line), unless no other cell is free. `place_in_cell` 0 puts "
             "an object on its cell's centre, so a cell is free only when its centre is clear; 1 "
             "moves a blocked centre to the cell's nearest clear point (the cell is free when it "
             "has one). The bench uses "
             f"`mask_revisits` = {number(dparams.get('mask_revisits'))}, `corridor_m` = "
             f"{number(dparams.get('corridor_m'))} m and `place_in_cell` = "
             f"{number(dparams.get('place_in_cell'))}:" if dparams else
             "**How DORE acts at evaluation time** (`scripts/eval_modes.sh`):",
             "",
             rules_table(dr, ("mask_revisits", "corridor_m", "place_in_cell"),
                         lambda rule: f"{rule[0]} | {rule[1]} m | {rule[2]}")]
    dore_act_paragraph = "\n".join(lines)
eval_default = summary.get("params", {}).get("hybrid_sac", {}).get("eval_mode", "?")
if isinstance(eval_default, float) and eval_default.is_integer():
    eval_default = int(eval_default)
# The floor (the paper's hybrid SAC), against what the bench measured.
paper_success = {"5": 92, "10": 86, "15": 66}
target_cells = []
for n in ("5", "10", "15"):
    c = summary["agents"].get("hybrid_sac", {}).get(n)
    if c:
        got = 100 * c["success_rate"]
        target_cells.append(f"N = {n}: {got:.0f} % against the paper's {paper_success[n]} % "
                            f"({'met' if got >= paper_success[n] else 'missed'})")
targets_line = "; ".join(target_cells) if target_cells else "not benched"

# Generalisation: the learned agents on fresh sets from a seed no choice was made on (seed 31,
# scripts/reproduce.sh), beside their success on the kept sets; the target is within 8 points.
held_out_path = os.path.join(root, "generalisation", "bench", "summary.json")
held_out_rows = []
if os.path.exists(held_out_path):
    held_out = json.load(open(held_out_path))
    for agent in ("hybrid_sac", "dore"):
        for n in ("5", "10", "15"):
            k = summary["agents"].get(agent, {}).get(n)
            f = held_out["agents"].get(agent, {}).get(n)
            if not k or not f:
                continue
            kept, fresh = 100 * k["success_rate"], 100 * f["success_rate"]
            # Judged on the difference as printed, so a float a hair past the limit cannot flip it.
            diff = round(fresh - kept, 1)
            held_out_rows.append(
                f"| {agent} | {n} | {kept:.0f} % ({k['episodes']}) | {fresh:.1f} % ({f['episodes']}) | "
                f"{diff:+.1f} | {'within 8 points' if abs(diff) <= 8 else 'more than 8 points apart'} |")
held_out_table = ("| agent | N | kept sets (episodes) | fresh sets, seed 31 (episodes) | points | target |\n"
                  "|---|---|---|---|---|---|\n" + "\n".join(held_out_rows)
                  if held_out_rows else "Not run yet (`scripts/reproduce.sh` runs it).")
# The planning-time targets: median per successful episode, <= 0.2 ms at N = 15 and at least 50x
# faster than vfh_plus in the same run.
def speed_cells_of(summary_):
    cells = []
    for n in ("5", "10", "15"):
        h = summary_["agents"].get("hybrid_sac", {}).get(n, {}).get("planning_time_ms")
        v = summary_["agents"].get("vfh_plus", {}).get(n, {}).get("planning_time_ms")
        if h and v:
            times = v["median"] / h["median"]
            cell = (f"N = {n}: {h['median']:.3g} ms against vfh_plus's {v['median']:.3g} ms, "
                    f"{times:.0f}x ({'met' if times >= 50 else 'missed'} the 50x)")
            if n == "15":
                cell += f", {'within' if h['median'] <= 0.2 else 'over'} the 0.2 ms"
            cells.append(cell)
    return cells


speed_cells = speed_cells_of(summary)
speed_line = "; ".join(speed_cells) if speed_cells else "not benched"
# The same two agents alone, one worker (scripts/reproduce.sh's results/timing/): the target's
# "on one core", without the oracle's planning beside them.
timing_runs = [json.load(open(os.path.join(root, "timing", f"run{r}", "summary.json")))
               for r in (1, 2, 3)
               if os.path.exists(os.path.join(root, "timing", f"run{r}", "summary.json"))]
timing_line = "not measured"
if timing_runs:
    # The median over the runs of each agent's median, per N, in the summary's own shape.
    merged = {"agents": {}}
    for agent in ("hybrid_sac", "vfh_plus"):
        for n in ("5", "10", "15"):
            medians = [t["agents"].get(agent, {}).get(n, {}).get("planning_time_ms", {}).get("median")
                       for t in timing_runs]
            medians = [m for m in medians if m]
            if medians:
                merged["agents"].setdefault(agent, {})[n] = {
                    "planning_time_ms": {"median": statistics.median(medians)}}
    timing_cells = speed_cells_of(merged)
    per_run = "; ".join(
        "run %d: %s" % (i + 1, ", ".join(
            "N = %s %.3g / %.3g ms" % (n, t["agents"]["hybrid_sac"][n]["planning_time_ms"]["median"],
                                       t["agents"]["vfh_plus"][n]["planning_time_ms"]["median"])
            for n in ("5", "10", "15")))
        for i, t in enumerate(timing_runs))
    timing_line = ("; ".join(timing_cells) + f" (the median of {len(timing_runs)} runs' medians; "
                   f"hybrid_sac / vfh_plus per run, {per_run})")

# The Python module: step overhead, VectorEnv throughput, a Python agent in Table 1.
python_section = "Not measured (run scripts/reproduce.sh)."
pb_path = os.path.join(root, "python", "python_bench.json")
if os.path.exists(pb_path):
    pb = json.load(open(pb_path))
    t = pb["targets"]
    over = pb["step_overhead_us_median"]
    vec_rows = "\n".join(
        f"| {n} | {v['steps_per_s_1_worker']:.0f} | {v['steps_per_s_2_workers']:.0f} | "
        f"{v['speedup']:.2f}x | {'met' if v['speedup'] >= t['vector_2_workers_speedup_min'] else 'missed'} |"
        for n, v in pb["vector"].items())
    py_table = ""
    table_path = os.path.join(root, "python", "bench", "table1.md")
    if os.path.exists(table_path):
        py_table = ("\n\n`PYTHONPATH=build/python /usr/bin/python3 -m ortamp.bench --agents "
                    "python:examples/python/random_agent.py:RandomAgent,random --objects 5 --episodes 50 "
                    "--overwrite --no-plots --out results/python/bench`: the example Python agent "
                    "(uniform actions, like the C++ `random`) in the same runner, on the kept N = 5 "
                    "set; its planning time includes the Python call and the conversions.\n\n" +
                    read(os.path.join("python", "bench", "table1.md")))
        # Neither agent succeeds, so Table 1 shows no planning time: per episode, over all.
        with open(os.path.join(root, "python", "bench", "episodes.csv"), newline="") as f:
            eps = list(csv.DictReader(f))
        per_agent = {}
        for r in eps:
            per_agent.setdefault(r["agent"], []).append(float(r["planning_ms"]) /
                                                        max(int(r["attempts"]), 1))
        py_table += ("\n\nPlanning time per act, median over all episodes' acts (Table 1 times "
                     "successful episodes only): " + ", ".join(
                         f"{a} {1000 * statistics.median(v):.1f} µs" for a, v in per_agent.items()) +
                     ".")
    python_section = f"""`{pb['command']}` (N = {pb['num_objects']}, random actions)

- **Overhead of the Python step over the C++ step: {over:.1f} µs** (median over
  {len(pb['step_overhead_us_runs'])} runs of {pb['overhead_steps_per_run']} steps; target ≤
  {t['step_overhead_us_max']} µs: {'met' if over <= t['step_overhead_us_max'] else 'missed'}). Per step: the
  wall time of `env.step` seen from Python minus the C++ step's own (`info["env_seconds"]`); the
  median C++ step was {pb['cpp_step_us_median']:.0f} µs (most random actions fail a first check).
- **VectorEnv, 2 worker threads against 1** (the same envs, seeds and actions; medians of
  {len(next(iter(pb['vector'].values()))['runs_1_worker'])} interleaved runs of
  {pb['vector_env_steps_per_run']} env steps; target ≥ {t['vector_2_workers_speedup_min']}x):

| envs n | steps/s, 1 worker | steps/s, 2 workers | speedup | target |
|---|---|---|---|---|
{vec_rows}

A batch waits for its slowest step, and random actions make step costs heavy-tailed (most fail at
once, a few plan arm motions for milliseconds): with 2 envs one slow step leaves the other worker
idle, so the speedup needs several envs per worker.{py_table}"""

cal = json.load(open(os.path.join(root, "calibration", "scene_calibration.json")))
reach, gaps = cal["reach"], cal["gaps"]

page = f"""# Results

Everything here was written by `scripts/reproduce.sh` at the commit that holds it; run it in a fresh
clone to reproduce (counts and success rates come out the same; timings vary with the machine).
Timings come from a shared 2-core machine: compare ratios within one run.

## Table 1 and Table 2 — `results/bench/`

`build/ortamp bench --agents hybrid_sac,dore,vfh_plus,random,oracle,nearest_first --objects 5,10,15 --episodes 50 --jobs {summary['jobs']} --overwrite --out results/bench` (`scripts/reproduce.sh` passes `--jobs $(nproc)`; `--overwrite` replaces the previous run's files)

On the 50 kept instances per N (`bench/instances`, seed 2023). Wall time of the whole bench:
{summary['wall_seconds']:.0f} s with {summary['jobs']} jobs.

### Ours

{read('bench/table1.md')}

{read('bench/table2.md')}

**Action attempts, like for like.** The paper's Table 1 counts them its own way: all six of its
cells fit, means and standard deviations to the printed digits, "a successful episode counts its
relocations (the final grasp not counted), a failed one counts M_a" (hybrid SAC at N = 15:
0.66 · 2.55 + 0.34 · 15 = 6.78, sample std 6.04; the baseline's successes each count 1, one
plan). Table 1 above shows that count ("paper's count", `attempts_paper` in `summary.json`)
beside ours ("every action", `attempts`: each action taken, the final grasp and failed ones
included). Compare the paper's numbers below with the paper's count:

| agent | N | attempts, paper's count | attempts, every action |
|---|---|---|---|
""" + "\n".join(attempt_rows) + f"""

Planning time of successful episodes, median and 90th percentile (ms), from `summary.json`:

| agent | N | successes | median | p90 |
|---|---|---|---|---|
""" + "\n".join(rows) + f"""

### The paper's (Lee, Kang, Kim; Table 1 and Table 2), for comparison

| Measure | N=5 Proposed | N=5 Baseline | N=10 Proposed | N=10 Baseline | N=15 Proposed | N=15 Baseline |
|---|---|---|---|---|---|---|
| Success rate (%) | 92 | 66 | 86 | 36 | 66 | 4 |
| Planning time (ms) | 1.35 (0.62) | 14.44 (36.34) | 2.02 (1.48) | 127.15 (429.12) | 2.83 (1.99) | 69.97 (82.96) |
| Number of action attempts | 1.52 (1.15) | 2.36 (1.91) | 2.86 (3.08) | 6.76 (4.36) | 6.78 (6.04) | 14.44 (2.77) |

| Measure (paper, Proposed) | N=5 | N=10 | N=15 |
|---|---|---|---|
| # of relocated obstacles | 1.22 (0.51) | 1.70 (1.08) | 2.55 (1.20) |

"Proposed" is the paper's hybrid SAC, our `hybrid_sac` (trained here, see below); "Baseline"
is its VFH+ baseline, our `vfh_plus`. Our instances are harder than the paper's: the target is never graspable at the
start, the gripper is a Robotiq 2F-85 (knuckles 149 mm wide at full opening), the base at its
nominal pose reaches only part of the board (see the calibration below), and every motion is
checked with IK, collision and planning; the oracle row is a floor on how many of them are
solvable (every success is a plan the environment executed), not a ceiling.

![planning time](bench/planning_time.png)
![attempts](bench/attempts.png)

## hybrid SAC, the paper's method — `results/models/hybrid_sac/`

`agents/hybrid_sac.cc` reads beside Fig. 2 and Eq. (1) of the paper; its hyperparameters are
`agents/hybrid_sac.json`, the same for every N (as in the paper), each overridable with `--param`.
Both temperatures are tuned (α_d toward 0.5 · log N, α_c toward −4). With α_d fixed at 0.05
(`--param autotune_alpha_d=0`, the setting of the previous shipped models) the N = 10 policy
settled on relocating obstacles and stopped trying the target: 1 % training success over the last
100 episodes at 60 K steps, 0 % on the validation set `results/eval_mode/validation` (seed 7,
screened like the kept sets; `ortamp bench --instances results/eval_mode/validation`). Tuned, a
probe with another training seed (`build/ortamp train --agent hybrid_sac --objects 10 --steps
60000 --seed 11 --out DIR`) ended at 7 % and 6 % on that set; the choice was made there, not on
the kept sets. Each model was trained on instances drawn freshly from the training seed (never the kept sets) by
the command beside it (`scripts/train_models.sh`; `scripts/reproduce.sh --train` reruns it), on
one thread of this 2-core machine. Each folder keeps the progress lines (`train.log`), the log per
episode (`train_log.csv`), the run's settings (`train_run.json`) and the curves:

{models_table}

None of the step counts is the paper's (Fig. 5: its models stop at 40 K, 60 K and 100 K steps):
N = 5 and N = 10 train longer, since their training success was still rising at the paper's counts in earlier builds
(N = 5 at 61 % in the last tenth of its 40 K steps at commit 7894300; N = 10 at 49 % over the last
100 episodes at 60 K and 58 % at 300 K at commit bfa0454), and N = 15, which starts from the
N = 5 checkpoint embedded and is fine-tuned at N = 15 for 300 K steps with its actor anchored to
that start (below, "A curriculum over N"; run as 150 K steps, then `--steps 300000 --resume`, which continues bit for bit; its `train.log`
holds both parts; its `--out` was a scratch folder, then moved here: `train_run.json` keeps that
`--out`, its `init_from` and its `params`, with `--resume` not written in its `command`). The
N = 5 model is the table's command as run by commit 631090a's code (beside the N = 10 run and,
for its last 55 K steps, two fine-tuning probes: its wall time counts them); today's code repeats
it, as far as checked: a 3000-step run of the same command gives the first 604 episodes of its
`train_log.csv` byte for byte. The N = 10 model is the run of the same command
with `--param obstacle_order=1` and another `--out`, made before `agents/hybrid_sac.json` took
that value as its default, to 300 K steps (the model shipped at commit cae8520), then continued
from its last checkpoint to 450 K (`--steps 450000 --resume`; a resumed run continues bit for
bit, `tests/test_learning.cc`): its settings are the file's now, so the table's command repeats
it, and its `train.log` holds both parts. The 150 K steps more gave 40 / 50 and 126 / 150 on the
two validation sets against 40 / 50 and 119 / 150 at 300 K (relocations per successful episode
2.33 and 2.03 against 2.17 and 2.05), so the script now runs 450 K. N = 5's training success over the last 100 episodes first
reached 90 % at {first_reaching("hybrid_sac", "05", 90)}; in the numbering order (commit bfa0454)
it took 102 K steps, about 12 minutes. Earlier history, each on the validation sets: N = 10 at
60 K steps 8 % and at 150 K 20 % with commit 4f2b87b's build; N = 15 trained at the paper's 100 K
steps (the model of commit 9c36937) 2 % and 6 %, and continued to 200 K no better. That build let
ATLAS answer LibTorch's matrix products (the link order, `CMakeLists.txt`); with OpenBLAS the same
commands took N = 5 1103 s against 2011 s and N = 10 625 s against 1233 s, each with a second
training beside it, as `scripts/train_models.sh` runs them.

**The obstacles in the order of the target's way in** (`obstacle_order` = 1,
`agents/obstacle_order.h`). The environment numbers the obstacles by their distance to the robot
(the paper's state), so the one that blocks the target can sit in any column of the state. What
blocks a grasp of the target is what lies on the gripper's way in (at yaw 0 it comes along +x,
from the front) or beside the target, so the networks now see the obstacles by their distance to
the ray from the target toward the robot (|Δy| in front of the target, the distance to the target
behind it), nearest first; act and the replay translate the chosen object between the two orders
(tested: the agent acts and learns as the same networks shown the reordered observations). It is
a permutation of the paper's state, no new input. Trained with it (and the side-wall rule below),
by the same commands, against the models of commit bfa0454 (numbering order; the side-wall rule
applied at evaluation too):

| model | validation, seed 7 | validation, seed 8 | training success, last 100 episodes |
|---|---|---|---|
| N = 5, 250 K steps, numbering | 48 / 50 | 145 / 150 | 91 % (90 % first at 102 K steps) |
| N = 5, 250 K steps, way-in order (shipped) | 48 / 50 | 148 / 150 | 93 % (90 % first at 11 K steps) |
| N = 10, 300 K steps, numbering | 36 / 50 | 106 / 150 | 58 % |
| N = 10, 94 K steps, way-in order | 41 / 50 | 126 / 150 | 74 % |
| N = 10, 300 K steps, way-in order | 40 / 50 | 119 / 150 | 81 % |
| N = 10, 450 K steps, way-in order (shipped) | 40 / 50 | 126 / 150 | 80 % |
| N = 15, trained there, 92 K steps, way-in order (stopped) | 8 / 50 | 19 / 150 | 12-14 % per 10 K steps from 40 K |

The first form tried kept the numbering and only moved the N_s − 1 obstacles nearest the way in to
the front, for the embedded N = 5 model (no retraining): 133 against 122 of 200 validation
episodes at N = 10, 45 against 48 at N = 15; not kept.

**Side walls** (`snap_wall_m` = 0.07 m). Of the failed placements of the N = 10 and N = 15 models
of commit bfa0454 on validation seed 8 (`results/curriculum/val8_hybrid_sac_shipped_*` at that
commit), 167 of 384 were the open gripper's linkage hitting a side wall of the shelf, every one
with the spot's centre within 0.070 m of the wall, though inside the place bounds (0.045 m from
it); of the 1571 successful placements 8 were that near. The continuous head does not depend on
the object chosen, so in such a state every object's relocation went to the same failing spot.
The snap now keeps its spot `snap_wall_m` from the side walls. Chosen at evaluation on those
models (`build/ortamp bench --agents hybrid_sac --models DIR --param hybrid_sac.snap_wall_m=W
--instances results/eval_mode/validation8 …`, both validation sets, N = 5 / 10 / 15 of 200 each):
0 m 194 / 133 / 48, 0.06 m 194 / 138 / 49, 0.07 m 193 / 142 / 49, 0.08 m 189 / 139 / 47. The
shipped models were trained with it.

**Spot snapping** (`snap_spot` = 1, `snap_gap_m` = 0.03 m, `sim/clear_spot.h`). Of the 476 steps
the previous N = 10 model (no snapping) took on the validation set (`eval_mode/val_mode2/` at
commit e7605e1), 163 were placements onto
another object (the place check's "spot overlaps object k"): at N = 10 the board has little
free room, and the Gaussian head's spot rarely lands in it. The agent now moves the spot its actor
names to the nearest one that keeps `snap_gap_m` to every other object before the environment
sees it, the continuous counterpart of DORE's mask of occupied cells; the replay keeps the actor's
own spot, so to the critics the snap is part of the environment. Probes at N = 10, 100 K steps
(`build/ortamp train --agent hybrid_sac --objects 10 --steps 100000 --seed 1 --out DIR --param
snap_spot=1 --param snap_gap_m=G`, commit 748be26's build), scored on the validation set:

| snapping | validation N = 10 | training success, last tenth |
|---|---|---|
| none (the previous shipped model, 150 K steps) | 8 % | 7.8 % |
| G = 0.01 m, the place check's clearance alone | 26 % | 20.9 % |
| G = 0.03 m (shipped) | 38 % | 29.8 % |

With 0.01 m the spots passed the place check but the open fingers then hit the neighbour on the
way in: 111 of that model's 155 failed placements on validation were approach-line collisions
with an object, against 56 of 86 with 0.03 m (DORE's `placement_gap_m` came to the same 0.03 m
for the same reason). Also tried and not kept, with snapping at 0.03 m: per-object heads (the
logits of π_d and each critic's N outputs from one small head applied to every object with
shared weights, reading h beside the object's position and its offset from the target): 5 %
training success over the last 100 episodes at 44 K steps against 28 % without them, at about a
third of the steps per second; the code was not kept.

**A clear way in for the snapped spot** (`snap_approach_m` = 0.095 m). With the gap alone, most
of the N = 10 model's remaining failed placements on validation (85 of 114, in eval mode 2)
were the carried object's approach line hitting an object in front of the spot. The snap now
also keeps out of the strip behind every other object (nearer the robot than the spot and
within `snap_approach_m` of its line along x: the open gripper's half-width in the scene's
corridor, 0.06 m, plus a radius), falling back to the gap alone when no spot is left. Chosen on
validation with the models of commit d97fca7 (trained without it) and eval mode 3
(`build/ortamp bench --agents hybrid_sac --models DIR --param hybrid_sac.snap_approach_m=W
--instances results/eval_mode/validation --objects 5,10,15 --episodes 50`):

| snap_approach_m | validation N=5 | N=10 | N=15 |
|---|---|---|---|
| 0 (gap only) | 92 % | 48 % | 2 % |
| 0.06 m | 92 % | 54 % | 4 % |
| 0.08 m | 92 % | 58 % | 4 % |
| 0.095 m (shipped) | 94 % | 56 % | 4 % |
| 0.11 m | 94 % | 54 % | 4 % |
| 0.13 m | 94 % | 50 % | 4 % |
| 0.16 m | 94 % | 52 % | 4 % |

Trained with it (a probe, `build/ortamp train --agent hybrid_sac --objects 10 --steps 100000
--seed 1 --out DIR --param snap_approach_m=0.095`), N = 10's training success in the last tenth
of 100 K steps was 52.3 % against 29.8 % for the same run with the gap alone (the table above),
and 58 % on validation; at N = 15 4.7 % and 2 %. The strips cost time: the snap takes
{figure('BM_NearestClearSpot/95')} at N = 15 against {figure('BM_NearestClearSpot/0')} with the
gap alone (`bench_micro`). With them act took 21.2 us at N = 15 at commit 9c36937 (11.4 us
before them), and the planning time per successful episode fell to 32x vfh_plus's at N = 5.
Two changes since, each giving the same actions bit for bit, made act 6.48 us at N = 15
and 3.09 us at N = 5 (14.4 us before; `bench_micro` at commit bfa0454): the plain actor's layers add each input's column to every output instead of
one dot product per output (the outputs are independent, so the loop vectorises, and a ReLU
that is off is skipped; the forward alone now takes {figure('BM_HybridSacAct/15/1/0')} at
N = 15, 13 us before), and the snap skips every candidate farther than a clear radial projection
or the best so far before testing it (1.72 us and 9.5 us before). Checked on 200 K random boards
against the previous snap (none differs) and on validation seed 8 with the shipped models of
commit 9c36937 (all 450 episodes the same: outcomes, attempts, failure causes). Cutting the
candidates to the edges' segments (still exact) made the snap no faster (9.9 us) and was not
kept. Now act takes {figure('BM_HybridSacAct/15/1/1')} at N = 15 and
{figure('BM_HybridSacAct/5/1/1')} at N = 5, the forward alone {figure('BM_HybridSacAct/15/1/0')}
at N = 15 (the way-in order's sort included), over 16 boards: the benchmark cycles through them
since the snap's search depends on the board and on the object moved. On the one board it timed
before, the untrained network in the way-in order moves another object, whose snap searches
longer, and the wall margin lengthens it too (in one build, 6.6 us with neither, 16.0 us with the
order alone, 11.0 us with the margin alone, 18.8 us with both). Within the 50 us target. Tried then and not kept: keeping the spot out of the
target's own way in as well (shipped since, at 0.115 m with the act rules below) (in front of the target within 0.08 or 0.11 m of its line): with the
way-in strips and the probe models, 92 / 56 / 2 % and 92 / 50 / 2 % on validation against
94 / 58 / 2 % without it; without the strips, on the models of commit d97fca7, 92 / 42 / 2 %
(0.08 m) and 90 / 42 / 2 % (0.11 m) against 94 / 42 / 2 % in eval mode 2, and a training probe
at N = 10 with 0.11 m was no better than the run without it (its success over the last 100
episodes was 24, 16 and 15 % at 43, 47 and 52 K steps; the run without it averaged 23 and 26 %
over steps 40-50 K and 50-60 K) and was stopped there. Nor starting each strip before its
object's centre (by 0.035 m, a radius, or 0.065 m, a radius and the finger tips' reach past the
spot): 94 / 56 / 4 % and 94 / 50 / 4 % with the models of commit d97fca7, 94 / 58 / 2 % and
94 / 56 / 2 % with the probe models, against 94 / 56 / 4 % and 94 / 58 / 2 % at the centre.

Tried at N = 10 before spot snapping and not kept, each one setting changed from the then
shipped ones (`build/ortamp
train --agent hybrid_sac --objects 10 --steps 100000 --seed 1 --out DIR --param …`, commit
4f2b87b's build; validation N = 10): `updates_per_step=2` 4 % and `hidden_units=256` 10 %, their
training success 1.6 % and 3.2 % in the last tenth, against 9.3 % in the same tenth of that
build's run with the shipped settings. The training success counts sampled
actions (exploration); the bench's uses the
evaluation rule below.
Success on the kept sets, the paper's figures as the floor: {targets_line}.
Planning time per successful episode, median, in the bench above (two workers, each agent
beside the others, the oracle's search included): {speed_line}. The same two agents alone on
one core (`results/timing/run1..3`: `build/ortamp bench --agents hybrid_sac,vfh_plus --objects 5,10,15
--episodes 50 --jobs 1`, three times, by `scripts/reproduce.sh` after the bench): {timing_line}.

**Generalisation** (`results/generalisation/`): on fresh sets from a seed that no training run
and no choice used (`build/ortamp instances --objects 5,10,15 --count 150 --seed 31 --queries 1
--out results/generalisation/instances`, screened like the kept sets), benched as the kept sets
are (`build/ortamp bench --agents hybrid_sac,dore --objects 5,10,15 --episodes 150 --instances
results/generalisation/instances --jobs 2 --no-plots --out results/generalisation/bench`). The
validation sets (seeds 7 and 8) are not a fair test of this, since every choice was made on them.

{held_out_table}

{curves_table}

**Rules for how act chooses, for the crowded boards** (evaluation only: training is the
paper's; each overridable with `--param hybrid_sac.NAME=V`). On validation seed 8 at N = 15, the
shipped models of commit acd39b3 failed 101 of 150 episodes, and in them 421 of the 1515 steps
were grasps of an obstacle whose every approach corridor held another object (the instance
generator's corridor rule, `graspableByCorridor` in `sim/instance.h`), 735 were relocations that
succeeded without clearing the target, and in one episode a blocker was set down again where it
stood (within a millimetre) thirteen times in a row: the snap moves a spot to the nearest clear
one, and the object's own place is clear of the others; each such step changes the state a
little, so eval mode 3 never saw it met again. Added one at a time, each chosen on the two
validation sets with the shipped models (`build/ortamp bench --agents hybrid_sac --instances
results/eval_mode/validation8 --objects 10,15 --episodes 150 --param hybrid_sac.NAME=V …`,
and the same on `results/eval_mode/validation` with 50):
- `reach_first` = 1: the argmax skips the objects the corridor rule finds blocked while another
  is left (the rule reads the observation: `Observation::approach_corridor` is the scene's);
- `min_move_m` = 0.03 m: it skips a relocation whose snapped spot is nearer than that to the
  object (tried 0.01 / 0.03 / 0.06 / 0.1 m: N = 10 40+128, 40+130, 40+129, 39+123; N = 15 24+64,
  24+64, 25+66, 23+66);
- `snap_target_way_m` = 0.115 m: a snapped spot keeps out of the target's way in, in front of it
  within that distance of its line along x (0.06 / 0.095 / 0.11 / 0.115 / 0.12 / 0.125 / 0.13 m:
  N = 10 41+127, 42+125, 42+128, 41+130, 41+129, 41+128, 41+126; N = 15 25+64, 25+63, 29+75,
  28+76, 28+74, 23+72, 24+65; the same rule without the two above, and on older models, is the
  one "tried and not kept" above);
- `tried_spot_m` = 0.02 m: in a state met again (eval mode 3, after a failure), the spot keeps
  out of squares that far either side of the spots sent there before (the continuous head does
  not depend on the object, so the next object went to the spot that had just failed; 0.01 /
  0.02 / 0.03 / 0.04 / 0.06 / 0.1 m: N = 10 43+134, 43+136, 42+136, 42+137, 42+136, 41+135;
  N = 15 28+80, 28+77, 27+77, 27+76, 26+73, 25+72).

| act rules (validation seed 7 + seed 8) | N = 5 | N = 10 | N = 15 |
|---|---|---|---|
| those of commit acd39b3 | 48 + 148 | 40 + 126 | 15 + 49 |
| + `reach_first` | 48 + 148 | 40 + 126 | 22 + 57 |
| + `min_move_m` | 48 + 148 | 40 + 130 | 24 + 64 |
| + `snap_target_way_m` | 48 + 148 | 41 + 130 | 28 + 76 |
| + `tried_spot_m` | 48 + 149 | 43 + 136 | 28 + 77 |
| + `base_on_rail` | 48 + 149 | 44 + 137 | 28 + 78 |
| + `act_snap_wall_m` | 48 + 149 | 47 + 140 | 29 + 81 |
| + the snap's fallback in order | 48 + 149 | 47 + 142 | 30 + 79 |
| + `failed_spot_m` (shipped) | 48 + 149 | 48 + 145 | 30 + 80 |

Two more, added in a later session for the failed steps that were left: a base command past
the rail's end at the shelf (the command range runs past it, `sim/scene_config.h`) failed its
base move in 14 of the failed steps at N = 10 (`base_on_rail` = 1 brings it back to the rail's
end; `Observation::base_x_min_m` and `base_x_max_m` are the rail's limits), and 93 of the failed
placements at N = 15 on seed 8 met a side wall with the gripper's linkage, every one of them at
the snap's wall distance of 0.07 m: the linkage stands 72 mm either side of the object at yaw 0
(`scenes/README.md`). `act_snap_wall_m` = 0.075 m keeps the walls that far in act (explore keeps
the trained `snap_wall_m`, 0.07 m; 0.0725 / 0.073 / 0.075 / 0.0775 / 0.08 m: N = 10 47+140,
47+140, 47+140, 43+137, 43+140; N = 15 29+81, 29+81, 29+81, 29+81, 28+81, the first and fourth
without `base_on_rail`). Tried with them and not kept then: a stricter reach test for
`reach_first`, the gripper's outline swept along each approach (the fingers' 0.06 m strip and,
from 20 mm behind the grasp point, the knuckles and linkage, 0.072 m either side): it told the
failed grasps of the N = 15 seed-8 episodes well (297 of 386 failed grasps and 4 of 1058
successful ones were blocked by it) and cut the failed grasps from 386 to 229, but success moved
by one episode (N = 5 48+148, N = 10 48+140, N = 15 29+82): the steps it saves go to relocations
that do not clear the target. Measured again with every later rule and the anchored N = 15 model,
as `reach_first` = 2 (`graspableBySweep`, `sim/grasp_sweep.h`: the scene's gripper at the
pre-grasp opening, and a yaw left out when the knuckles would meet a side wall), it is the
default now: validation seed 7 + seed 8 N = 5 49 + 149, N = 10 48 + 146, N = 15 32 + 86 against
48 + 149, 48 + 145 and 32 + 84 with the corridor rule (`--param hybrid_sac.reach_first=1`), and
on seed 8 at N = 15 the failed grasps fell from 380 to 209 of the steps (of obstacles 254 to
152, of the target 126 to 57; the `ii` codes in the `failures` column of `episodes.csv` at N = 15,
209 in `results/eval_mode/val8_mode3`, 380 in the same bench with
`--param hybrid_sac.reach_first=1`). A wider approach strip for the snap, 0.1 / 0.105 / 0.11 m: N = 10
46+141, 46+139, 46+135; N = 15 28+74, 27+66, 27+68.

And two for the spot, from the same sessions' traces of N = 15: when no spot cleared every box,
the snap let them all go at once, the target's way and the tried spots with the way-in strips,
and the next object went to the same failing spot (object after object, in states that differed
only by a far-away move). Now the act-only boxes go first and the way-in strips only after them
("the snap's fallback in order" above), and `failed_spot_m` = 0.04 m keeps a spot out of squares
that far either side of the spots of the episode's failed relocations (a step that left the state
as it was; its grasp may have been what failed) in every later state, where `tried_spot_m` holds
only in the state met again (0.02 / 0.03 / 0.04 / 0.05 / 0.06 m: N = 10 47+143, 48+143, 48+145,
47+145, 47+145; N = 15 30+77, 29+78, 30+80, 30+80, 29+77).

Tried with the first two rules (`reach_first`, `min_move_m`) and not kept: the target whenever the corridor rule finds it open (41 + 129 and
24 + 65 against 40 + 130 and 24 + 64 at N = 10 and 15); a wider corridor in the rule, 0.07 or
0.08 m against the scene's 0.06 m (N = 10 40 + 123 and 37 + 118, N = 15 19 + 60 and 16 + 54);
a wider snap gap at act, 0.04 or 0.05 m (N = 10 38 + 125 and 41 + 118, N = 15 12 + 45 and
8 + 35). With all four rules the choice of models was checked again: the 300 K N = 10 model
gives 46 + 134 against 43 + 136 for the shipped 450 K one, the N = 5 model embedded at N = 10
42 + 126, and the N = 10 model embedded at N = 15 18 + 54 against 24 + 64 for the N = 5 model
(both with the first two rules), so the models are unchanged (180 against 179 of 200 at N = 10
was taken as a tie). Also tried: training at N = 15
with the corridor rule as an action mask (explore sampled π_d over the open objects only, and
the losses' π_d and the discrete target entropy, 0.5 · log of the open objects, per state; a
`mask_blocked` setting in this session's code, not kept), 100 K steps with `--seed 1`: from
scratch 9 + 38, and from the N = 5 checkpoint embedded 14 + 43 at N = 15, against 24 + 64 for
the N = 5 model embedded with the rules of the time; their training success over the last 100
episodes stayed at 11-27 % and 13-34 % throughout. The rules cost act time: bench_micro's act at
N = 15 is {figure('BM_HybridSacAct/15/1/1')} (24.7 us before them). In a first form every
object's corridor was tested and the forward rerun for each skipped candidate (41.2 us);
`choose()` now ranks the candidates once and tests each only when its turn comes, with the same
actions in all 600 validation episodes (34.5 us in the run right after that change, on a quiet
machine: this figure moves by about 20 % between runs). On validation seed 8 at N = 10, one act took 15.6 us on average with the
rules and 14.4 us without them (`--jobs 1`).

**How the agent acts at evaluation time** (`scripts/eval_modes.sh`: the shipped models, 50
instances per N on seed 7 and on the kept sets, 150 on seed 8). A failed step leaves the state unchanged, so a deterministic policy repeats its
failure until M_a; and a deterministic policy can move obstacles round a cycle of successful
relocations until M_a (at N = 15 the mode-2 policy mostly moved the nearest obstacle back and forth
in the front row). The choice is made on two validation sets screened like the kept sets but
drawn from other seeds (`results/eval_mode/validation`, 50 per N from seed 7, and
`results/eval_mode/validation8`, 150 per N from seed 8), by the total over both and all N, and
shown on the kept sets as well. The second set was added when the retrained models put modes 0,
2 and 3 within one episode of each other on the first (80, 80 and 79 of 150). The bench uses
`eval_mode` = {eval_default}:

{eval_table}

**A curriculum over N** (`scripts/eval_curriculum.sh`). The networks see the obstacles nearest
the target's way in first, so a model for a smaller N_s can act at N: `ortamp train --steps 0
--init-from` embeds its networks (`startFrom` in `agents/hybrid_sac.cc`). The first layer's
weights for the states of the N − N_s farther obstacles are 0 and their logits sit 10 below the
source's lowest bias, so the embedded actor acts on the target and the N_s − 1 obstacles nearest
its way in exactly as the source did on a board of those objects alone (tested, in both orders)
and chooses a farther obstacle last; the snap still keeps every spot clear of all N objects.
Trained at N = 15 (way-in order, 92 K steps, above) the model scored 27 of the 200 episodes of
the two validation sets; embedded, the smaller models do better there. The shipped N = 15 model
is the N = 5 checkpoint embedded and then fine-tuned with `anchor_kl` (below); the "shipped" row
at N = 15 is that model, the n05 row the N = 5 model embedded as it is, at N = 10 the model
trained at N = 10:

{curriculum_table('hybrid_sac')}

Fine-tuning the embedded N = 5 model at N = 15 without an anchor lost what it had. Probes (`build/ortamp train
--agent hybrid_sac --objects 15 --steps 60000 --seed 1 --init-from
results/models/hybrid_sac/n05/FILE --out DIR --param …`), each with a training success over the
last 100 episodes of 20-24 % in its first 3-4 K steps (before its actor learned), and falling
once it learned:
- from `model.pt` (the actor; fresh critics), the temperatures tuned, `actor_delay=5000`: 2 % at
  44 K steps, α_d rising from 0.05 to 0.58 toward its target entropy 0.5 · log 15 (stopped);
- from `model.pt`, the temperatures fixed (α_d 0.01, α_c 0.03), `lr_actor=0.0001`,
  `actor_delay=10000`: 8-10 % from 12 K to 47 K steps (stopped);
- from `checkpoint.pt` (its critics embedded as well: a farther obstacle valued as the farthest
  one seen, less one relocation), temperatures fixed at 0.01 and 0.03, `actor_delay=2000`: 3 % at
  6.5 K steps with the default `lr_actor` (stopped); with `lr_actor=0.0001` 14 % at 60 K steps
  and 14 % and 11 % on the two validation sets, against 20 % and 25 % for the embedded model as
  it is;
- from `checkpoint.pt` with the temperatures fixed at the N = 5 run's final values (α_d 0.95,
  α_c 0.037): 2 % (stopped at 35 K steps).

In the way-in order, from the shipped N = 10 model's `checkpoint.pt` (its critics embedded too;
`build/ortamp train --agent hybrid_sac --objects 15 --steps 60000 --seed 1 --init-from
DIR/checkpoint.pt --out DIR --param actor_delay=2000 …`), the temperatures tuned: with the
default `lr_actor` 0 % training success at 60 K steps (α_d rose to 2.2); with
`lr_actor=0.0001` 22-26 % per 10 K steps throughout, and 12 / 50 and 30 / 150 on the validation
sets, against 12 / 50 and 49 / 150 for that model embedded as it is and 15 / 50 and 49 / 150 for
the N = 5 model embedded.

**The anchored fine-tuning, shipped** (`anchor_kl`, `agents/hybrid_sac.cc`). Each of those runs
started from the embedded behaviour and left it within a few thousand steps: the fresh or
embedded critics misvalue the unseen objects, and α_d rises toward a target entropy
(0.5 · log 15 nats) far above the embedded policy's. With `anchor_kl` = β the actor's loss gains
β · KL(π ‖ π_0), π_0 the embedded actor, frozen (discrete part exact, continuous part between the
Gaussians before the tanh; `anchorKl`, tested against hand values), so the policy leaves the
start only where the critics find it worth the divergence. From the N = 5 `checkpoint.pt`, the
temperatures tuned, `--seed 1`; validation seed 7 + seed 8 at N = 15 with the bench's act rules,
against 30 + 80 for the N = 5 model embedded as it is:

| run | 150 K steps | 300 K steps | training success, last 100 episodes (sampled, no act rules) |
|---|---|---|---|
| β = 2 (shipped) | 30 + 83 | 32 + 84 | 24-32 % per 10 K steps (7-42 % over any 100 episodes); α_d peaked at 4.9 near step 19 K, 4.0 at the end |
| β = 1, `target_entropy_d_ratio` = 0.3 | 30 + 82 | 29 + 81 | 13-33 %; α_d about 1.0 |

The choice was made on the validation sets; training success, with the policy sampled and none
of the act rules, stayed where the embedded start had it.

**Exploring by act's rules, tried** (`explore_act_rules`, default 0). The bench acts by the argmax
and the act-only rules, which lift the sampled policy's success of about a quarter of the
episodes to over half, so the critics learned about states the bench's episodes rarely meet.
With `explore_act_rules` = p a share p of the training episodes (drawn from each episode's seed)
is explored by act itself; SAC learns off-policy, so those transitions count as any other. The
same command as the shipped model's with `--steps 150000 --param explore_act_rules=P`, validation
seed 7 + seed 8 at N = 15, against 30 + 83 for the shipped run at 150 K steps and 32 + 84 at 300 K:

| p | validation | relocations per successful episode | training success, last 100 episodes |
|---|---|---|---|
| 0.5 | 33 + 78 | 3.05 | 24-50 % per 100 episodes from 70 K steps; α_d up to 5.0 |
| 1 | 30 + 83 | 3.12 | 45-69 % per 100 episodes from 70 K steps; α_d up to 4.6 |

Training success rose (those episodes act as the bench does), validation did not: not shipped.

**More act rules tried at N = 15, not kept** (the shipped model with `reach_first` = 1, before
the footprint became the default; validation seed 7 + seed 8 against 32 + 84 = 116 of 200; the
code stayed out of the repository):
- The candidates ranked by the critics of the model's checkpoint instead of by the logits, at the
  argmax's a_c: min_j Q_j alone 30 + 76; min_j Q_j + w log π_d with w = 0.5 / 1 / 2 / 4 / 6 / 10 /
  20: 105 / 114 / 114 / 118 / 117 / 115 / 114. None is clearly better than the logits (116).
- The target's blockers first: the open objects in the target's least-blocked approach strips
  before any other, then (depth 2, 3) the blockers of those strips' blockers: 116 at each depth
  (relocations per successful episode 3.29 / 3.28 / 3.28 against 3.34).
- Spots kept out of the target's angled approach strips (yaw ±15°, ±30°; half-widths 0.05 to
  0.08 m): 107 to 117. A wider corridor in `reach_first` (0.065 / 0.07 / 0.075 / 0.08 m against
  the scene's 0.06 m): 114 / 105 / 94 / 90.
- The obstacles already relocated in the episode skipped while another open one is left (an
  obstacle within 5, 10 or 20 mm of a spot a relocation put one on): 104 for each.

And with the footprint (`reach_first` = 2, 32 + 86 = 118): the target's blockers first as above,
their strips now the footprint's (`sweptStrips`), at depth 1 / 2 / 3: 119 / 120 / 120; spots kept
out of the target's footprint strips by the same staircase of boxes (0.03 m slices, the footprint's
half-width plus a radius), the emptiest strips / every strip / those within one blocker of the
emptiest: 116 / 115 / 115, and with the blockers first at depth 2: 116 / 114 / 115 (0.06 m
half-width, emptiest strips: 115). In the snap's search (`nearestClearSpot`), testing the circle
and the box that blocked the last candidate first gives the same answers, 9 % faster on the 2431
recorded N = 15 queries; the 50x target at N = 15 needs about 37 % off all of act, so it was left.

The failed episodes (seed 8) mostly hold 5 to 15 successful relocations of 2 to 7 distinct
obstacles, often the same one moved again, and 1 to 10 failed steps, most of them grasps whose
gripper linkage (72 mm either side of the pads) meets a neighbour the corridor rule let pass.


## DORE, the grid-map DQN planner — `results/models/dore/`

`agents/dore.cc` (its header lists the choices made where DORE's abstract leaves them open):
two deep Q-networks in sequence on an occupancy image of the board (plus, per cell, where in
it an object's centre lies and where the cell is), the first choosing the cell
of the object to move (the target's cell: grasp it), the second the cell it goes to, Double DQN
with target networks, epsilon-greedy over the valid cells, invalid objects and cells masked; the
base stays at its nominal pose (DORE plans no base motion). Its hyperparameters are
`agents/dore.json`, the same for every N; it was trained by the same loop as hybrid SAC
(`ortamp train --agent dore`, `scripts/train_models.sh dore`). It trains at N = 5 with the
paper's 40 K steps; its networks are fully convolutional, so their weights do not depend on N, and
the N = 10 and N = 15 models are the N = 5 model as it is (`--steps 0 --init-from`). That was
chosen on both validation sets (`scripts/eval_curriculum.sh`; the "shipped" row is that model
too):

{curriculum_table('dore')}

The model fine-tuned at N = 10 from it (60 K steps, epsilon from 0.5 instead of 1, the replay,
optimizers and schedule afresh: the model shipped at commit 9c36937) scored 42 % and 35 % there
(`results/eval_mode` at commit c11eaf5, both rules on), and as the N = 15 model 2 % and 4 %.
Every fine-tuning at N = 15 tried before (`build/ortamp train
--agent dore --objects 15 --steps 100000 --seed 1 --init-from results/models/dore/n10/model.pt
--out DIR` with `--param eps_start=0.5`, with `eps_start=0.2`, and with `eps_start=0.05
--param lr=0.0001`, commit 4f2b87b's build) ended with 0 % on validation: the N = 15 training
drifts toward relocating without end (its training success fell from about 3 % in the first
tenth to 0-1 %). The
placement cells keep 0.03 m to every other object (`placement_gap_m`), room for the open fingers
beside a neighbour: with 0.01 m most failed placements were the gripper's retreat hitting one.

{dore_act_paragraph}

Both rules came from the greedy policy's episodes: on the kept N = 10 set the models of commit
d97fca7 made 333 successful relocations against 16 tries at the target, 292 of them into the
front row of cells, moving the same few obstacles round (`results/bench/episodes.jsonl` at that
commit). The corridor is also a mask during training, so the shipped models were
retrained with it by the same commands; with the models of commit d97fca7 and the corridor at
evaluation only, validation gave 36 / 34 / 4 % (`build/ortamp bench --agents dore --models DIR
--instances results/eval_mode/validation --objects 5,10,15 --episodes 50`, both rules on), and
with neither rule 36 / 30 / 4 %. Also tried and not kept: masking placement cells whose own way
in is blocked (an object in front of the cell within 0.06 or 0.095 m of its line, the rule
hybrid SAC's snap uses): 36 / 42 / 2 % on validation with the retrained models, no change.

`place_in_cell` came from the N = 15 episodes on validation seed 8 (the shipped models, commit
cae8520): 772 failed grasps of the target against 8 successful ones, most of them the target
tried again and again in one state. With 15 objects on the 4 x 9 cells few cell centres keep
0.09 m to every object, so every relocation's placement mask was empty, every object was
masked, and the agent fell back on the target until M_a. Putting the object at the cell's clear
point nearest its centre when the centre is blocked (`dore::placementSpot`, the nearest clear
spot of `sim/clear_spot.h` within the cell) gave 41 / 76 / 29 of 150 on validation seed 8 and
18 / 26 / 8 of 50 on seed 7, against 41 / 62 / 8 and 18 / 22 / 2 with cell centres only (the
table above has the measured rows). It is a rule of act only, like `mask_revisits`: training
keeps to the cell centres. Retraining the N = 5 model with the rule in training as well
(`build/ortamp train --agent dore --objects 5 --steps 40000 --seed 1 --out DIR` with the rule on
in explore) ended at 15 % training success over the last 100 episodes against 35 %, and 32 / 63 /
28 and 17 / 20 / 6 on the two validation sets: not kept.

{dore_models_table}

{dore_curves_table}

The log's `alpha_c` column holds DORE's epsilon, `critic_loss` the loss of the first network and
`actor_loss` that of the second.

### DORE against hybrid SAC, on the kept sets (the bench above)

{dore_compare}

{dore_verdicts}

**Targets:** {dore_targets_line}.

### What DORE's cost grows with (`bench_micro`, untrained weights: the cost does not depend on them)

| N | cell size: grid | channels | act (both networks) | one update (both networks, batch 64) |
|---|---|---|---|---|
{dore_cost_rows}

act runs both networks through plain copies of their weights (`PlainGridQNet` in
`agents/dore.cc`: cell-major data, each weight transposed so a layer adds one input's column to
all outputs of a cell, and inputs of 0 skipped), not through LibTorch, whose per-call overhead on
a 4 x 9 grid was most of act's time (147 us at N = 15 before, both networks). The sums run in
another order than LibTorch's, so the values agree to rounding (checked at every copy, and in
`tests/test_dore.cc` against LibTorch's choices at both grid sizes); with the shipped models all
450 episodes of validation seed 8 had the same outcomes, attempts and failures as with LibTorch's
act, at about a fifth of the time per act in the bench (0.36 / 0.37 / 0.59 ms per act against
0.08 / 0.08 / 0.11 ms at N = 5 / 10 / 15, medians, with two trainings running beside it); in
`bench_micro` act takes {figure('BM_DoreAct/15/80/16')} at N = 15 (147 us through LibTorch). That
includes `place_in_cell`'s search of every blocked cell of a placement mask for a clear point,
against the objects within the gap of the cell only (40.1 us without the rule at commit cae8520,
233 us with it searching against every object at commit 83d0b03; the same spots). Training still
runs LibTorch's networks.

The networks' weights do not depend on the grid (fully convolutional), so the cost follows the
cells: halving the cell size quadruples them (36 to 144), which costs the update
{ratio('BM_DoreUpdate/15/40/16', 'BM_DoreUpdate/15/80/16')} and act
{ratio('BM_DoreAct/15/40/16', 'BM_DoreAct/15/80/16')} at N = 15. N does not enter the networks
(the image has the same size for any N); it changes the masks and how many network passes act
makes on a given state (one to grasp the target, two for a relocation; none for an object with no
free cell), which is the difference between the N = 5 and N = 15 rows. The shipped width is 16
channels per convolution; 32 cost act {ratio('BM_DoreAct/15/80/32', 'BM_DoreAct/15/80/16')} and
the update {ratio('BM_DoreUpdate/15/80/32', 'BM_DoreUpdate/15/80/16')} as much at N = 15.

## Scene calibration — `results/calibration/`

`build/ortamp calibrate --out results/calibration/scene_calibration.json` (then
`scripts/plot_calibration.py` draws `reach.png`)

Measured with the environment's own grasp check (IK, approach lines, lift, planned motions,
collisions), a lone object on a {1000 * reach['grid_m']:.0f} mm grid of {reach['poses']} positions,
base positions every {1000 * reach['base_step_m']:.0f} mm along the rail:

| graspable from | share of the board |
|---|---|
| the nominal base (x = {reach['nominal_base_x_m']:.2f} m) | {100 * reach['from_nominal_share']:.1f} % |
| the best single base position (x = {reach['best_base_x_m']:.2f} m) | {100 * reach['from_best_base_share']:.1f} % |
| some base position on the rail | {100 * reach['from_any_base_share']:.1f} % |

The gap a neighbour must leave for the target to be graspable from some base (target at x =
{gaps['target_x_m']:.2f} m, search step {1000 * gaps['resolution_m']:.0f} mm):
{1000 * gaps['side_neighbour_m']:.1f} mm beside it, {1000 * gaps['front45_neighbour_m']:.1f} mm
at 45° towards the robot; a lone object needs {1000 * gaps['side_wall_m']:.1f} mm to a side wall.

![reach](calibration/reach.png)

The exported scene of instance 0 of the N = 10 set is `scene/n10_instance0.xml` (`ortamp export`;
keyframe `home`, objects as free bodies resting on the board) and the robot's URDF is
`scene/panda_husky.urdf` (`ortamp urdf`, the same file as `scenes/panda_husky.urdf`).

## One episode, as pictures — `results/episode/`

`build/ortamp render-episode --agent vfh_plus --instance bench/instances/n05.json --index 2 --out results/episode`

![contact sheet](episode/contact_sheet.png)

## Instance sets — `results/instances/`

`build/ortamp instances --objects 5,10,15 --count 50 --seed 2023 --out results/instances`

The same files are kept in `bench/instances/` (reproduce.sh checks they are byte-identical): these
are the fixed instances every agent is compared on.

Each candidate is drawn with `object.generation_gap_m` (0.03 m) between objects and to the side
walls, then screened by the environment's own checks: its target must not be graspable at the
start (every approach yaw, the base swept along the rail in 2 cm steps), and the relaxed test
must not prove it unsolvable (the target still not graspable with every obstacle that can ever
move removed); a rejected candidate is replaced by the next draw. Each kept instance is then
certified by the `oracle`'s search run as an episode through the Env: the actions that grasped the
target are stored with the episode seed (`ortamp play --instance bench/instances/nNN.json --index I
--certificate` replays them; a search that finds no plan is run again with a second and a third
episode seed, since RRT-Connect's draws decide which relocations it sees as feasible), or the
instance is "uncertified" with what the search tried.

{certificates}

## Renders — `results/renders/`

`build/ortamp render --instance bench/instances/nNN.json --index 0 --view front|top --width 960 --height 720 --out ...`

Instance 0 of each set, the robot at its nominal base pose and home arm configuration; the target
is red, the obstacles blue. The top view hides the upper board.

| N | front | top |
|---|---|---|
| 5 | ![](renders/n05_instance0_front.png) | ![](renders/n05_instance0_top.png) |
| 10 | ![](renders/n10_instance0_front.png) | ![](renders/n10_instance0_top.png) |
| 15 | ![](renders/n15_instance0_front.png) | ![](renders/n15_instance0_top.png) |

## A scripted episode — `results/play/`

`build/ortamp play --instance tests/data/one_blocker_instance.json --actions tests/data/one_blocker_actions.json --trajectory results/play/one_blocker_trajectory.json > results/play/one_blocker_steps.jsonl`

Two objects: the target at (1.00, 0.05) and an obstacle 10 cm in front of it. Step 0 moves the
obstacle aside (all four sub-actions pass), step 1 grasps the target (terminated, reward +10).

## The Python module — `results/python/`

{python_section}

## Micro benchmarks — `results/bench_micro.json`

`build/bench_micro --benchmark_repetitions=3 --benchmark_report_aggregates_only=true --benchmark_out=results/bench_micro.json --benchmark_out_format=json`

Google Benchmark's JSON: instance generation (N = 5, 10, 15), one full MuJoCo collision pass and
the fast collision verdict (15 objects), a 640 × 480 OSMesa render (`fps`), a warm-started IK
solve, and full environment steps that pass all four sub-actions (`median_ms`, `p99_ms` over 300
such steps from the N = 10 set), and what a training loop sees: random actions, most of them failing
a check (`steps_per_s`). Medians of three repetitions:

| benchmark | measured | target |
|---|---|---|
{micro_rows}
"""
tmp = os.path.join(root, "README.md.tmp")
with open(tmp, "w") as f:
    f.write(page)
os.replace(tmp, os.path.join(root, "README.md"))
