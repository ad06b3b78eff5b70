#!/usr/bin/env python3
"""Check many exported models with Storm (stormpy 2.0) in one Python process.

Usage: storm_batch.py MANIFEST.json OUT.json

MANIFEST is {"jobs": [JOB, ...]} where a JOB is
  {"id": "robot5/product",
   "format": "prism" | "explicit",
   "model": "m.prism"            (prism)   |  "tra": "m.tra", "lab": "m.lab",
                                              "trew": "m.risk.trew" or null,
                                              "srew": null              (explicit)
   "vars": ["x", "y", "q"],      (prism: variable order of the state keys)
   "queries": [{"name": "sat", "property": "Pmax=? [ G !\"acc\" ]",
                "restrict_avoid": null | "acc"}, ...]}

OUT is {"storm": "<version>", "results": {id: RESULT}} where RESULT is
  {"states": n, "choices": m, "transitions": t,
   "queries": {name: {"values": {key: value}, "region": [key, ...] | null}}}
or {"error": "..."} for a job (or a query) that failed.  A state key is
"x=5,y=5,q=3" built from Storm's state valuations in the order of "vars"
(prism format), or the state index (explicit format).  Infinite values are
written as the string "inf".

Numerics: models are built over doubles and checked in Storm's sound
environment with an ABSOLUTE precision of 1e-12 (stormpy's default is relative
1e-6, too loose for a 1e-8 comparison).

restrict_avoid LABEL: before checking, the MDP is cut down to the states from
which LABEL can be avoided surely (Pmin[F LABEL] = 0, a graph computation) and,
in them, to the choices whose successors all stay there, so the optimisation
ranges over the schedulers that never reach LABEL.  "region" then lists the
states of that sub-MDP (with "acc" = the automaton sink it is the winning
region W, and the kept choices are W_p).
"""

import json
import math
import sys
import traceback

try:
    import stormpy
    from stormpy import environments as envs
except ImportError as exc:  # reported to the Rust test, which decides to skip or fail
    sys.stderr.write(f"storm_batch.py: cannot import stormpy: {exc}\n")
    sys.exit(3)

PRECISION = "1e-12"


def environment():
    """Sound solver environment with an absolute precision of 1e-12."""
    env = envs.sound()
    for solver in (env.solver().min_max(), env.solver().native()):
        solver.precision = stormpy.Rational(PRECISION)
        solver.relative_termination_criterion = False
    return env


def key_of(model, state, variables):
    """The state key: 'x=5,y=5,q=3' in the order of `variables`, else the index."""
    if not variables or not model.has_state_valuations():
        return str(state)
    val = json.loads(str(model.state_valuations.to_json(state)))
    parts = []
    for v in variables:
        x = val[v]
        parts.append(f"{v}={str(x).lower() if isinstance(x, bool) else x}")
    return ",".join(parts)


def number(v):
    f = float(v)
    if math.isinf(f):
        return "inf"
    return f


def avoid_region(model, label):
    """(submodel, new->old state list) for the sure-avoid-`label` restriction."""
    formula = stormpy.parse_properties(f'Pmin=? [ F "{label}" ]')[0]
    prob0, _ = stormpy.analysis.compute_prob01_states(model, formula)
    region = prob0
    if region.get_number_of_set_bits() == 0:
        return None, []
    matrix = model.transition_matrix
    rows = []
    for s in range(model.nr_states):
        if not region.get(s):
            continue
        for row in range(matrix.get_row_group_start(s), matrix.get_row_group_end(s)):
            if all(region.get(e.column) for e in matrix.get_row(row) if float(e.value) != 0.0):
                rows.append(row)
    choices = stormpy.datastructures.BitVector(model.nr_choices, rows)
    # The submodel builder wants its initial states inside the region; values are
    # read per state, so make the whole region initial.
    model.set_initial_states(region)
    sub = stormpy.transformations.build_submodel(model, region, choices)
    return sub.model, list(sub.new_to_old_state_index_mapping)


def storm_explicit(job):
    """Storm's explicit dialect from PRISM's explicit files, next to them.

    PRISM: .tra starts with a counts line and MDP rows end with the action name;
    .lab declares `0="init" 1="deadlock" ...` and rows are `state: indices`;
    .trew/.srew start with a counts line.  Storm: .tra starts with the model hint
    (`mdp`/`dtmc`) and rows have no action; .lab is `#DECLARATION names #END` then
    `state name name`; reward files have no counts line.  Returns the new paths.
    """
    with open(job["tra"]) as f:
        lines = f.read().splitlines()
    fields = len(lines[0].split())
    kind = "mdp" if fields == 3 else "dtmc"
    width = 4 if kind == "mdp" else 3
    tra = job["tra"] + ".storm"
    with open(tra, "w") as f:
        f.write(kind + "\n")
        for row in lines[1:]:
            f.write(" ".join(row.split()[:width]) + "\n")
    with open(job["lab"]) as f:
        lab_lines = f.read().splitlines()
    names = {}
    for decl in lab_lines[0].split():
        i, name = decl.split("=", 1)
        names[i] = name.strip('"')
    lab = job["lab"] + ".storm"
    with open(lab, "w") as f:
        f.write("#DECLARATION\n" + " ".join(names.values()) + "\n#END\n")
        for row in lab_lines[1:]:
            state, ids = row.split(":", 1)
            f.write(state + " " + " ".join(names[i] for i in ids.split()) + "\n")
    out = {"tra": tra, "lab": lab, "trew": None, "srew": None}
    for key in ("trew", "srew"):
        if job.get(key):
            with open(job[key]) as f:
                body = f.read().splitlines()[1:]
            out[key] = job[key] + ".storm"
            with open(out[key], "w") as f:
                f.write("\n".join(body) + "\n")
    return out


def build(job, prog, props):
    """The sparse model of a job: from the PRISM program, or the explicit files."""
    if prog is not None:
        opts = stormpy.BuilderOptions(props)
        opts.set_build_all_labels()
        opts.set_build_all_reward_models()
        opts.set_build_state_valuations()
        opts.set_build_choice_labels()
        return stormpy.build_model[float](prog, options=opts)
    files = storm_explicit(job)
    return stormpy.build_model_from_explicit(
        files["tra"], files["lab"],
        state_rewards=files["srew"], transition_rewards=files["trew"])


def run_job(job, env):
    queries = job["queries"]
    if job.get("format", "prism") == "prism":
        prog = stormpy.parse_prism_program(job["model"])
        props = [stormpy.parse_properties(q["property"], prog)[0] for q in queries]
    else:
        prog = None
        props = [stormpy.parse_properties(q["property"])[0] for q in queries]
    model = build(job, prog, props)
    variables = job.get("vars") if prog is not None else None
    out = {"states": model.nr_states, "choices": model.nr_choices,
           "transitions": model.nr_transitions, "queries": {}}
    for q, prop in zip(queries, props):
        try:
            check_model, new_to_old = model, list(range(model.nr_states))
            if q.get("restrict_avoid"):
                # the restriction changes the initial states: work on a fresh build
                fresh = build(job, prog, props)
                check_model, new_to_old = avoid_region(fresh, q["restrict_avoid"])
                if check_model is None:
                    out["queries"][q["name"]] = {"values": {}, "region": []}
                    continue
            res = stormpy.model_checking(check_model, prop, environment=env)
            values = {key_of(model, old, variables): number(res.get_value(new))
                      for new, old in enumerate(new_to_old)}
            region = sorted(values) if q.get("restrict_avoid") else None
            out["queries"][q["name"]] = {"values": values, "region": region}
        except Exception as exc:  # one failing query must not hide the others
            out["queries"][q["name"]] = {"error": f"{type(exc).__name__}: {exc}"}
    return out


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    with open(argv[1]) as f:
        manifest = json.load(f)
    env = environment()
    results = {}
    for job in manifest["jobs"]:
        try:
            results[job["id"]] = run_job(job, env)
        except Exception as exc:
            results[job["id"]] = {"error": f"{type(exc).__name__}: {exc}",
                                  "trace": traceback.format_exc(limit=3)}
    with open(argv[2], "w") as f:
        json.dump({"storm": stormpy.__version__, "results": results}, f)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
