"""Storm's build of PRISM-language files, as JSON lines (one per job) on stdout.

Input (stdin): a JSON list of jobs {"path", "consts", "compat", "mp", "props": [..]}.
Output per job: {"path", "type", "states", "choices", "transitions", "initial",
"labels": {name: count}, "values": [..], "detail" (with "detail": true in the job),
"per_initial" (with "per_initial": true)} or {"path", "error"}; `values` are the
results of `props` (e.g. `Pmax=? [F "l"]`) at the (first) initial state, `per_initial`
per property the result at every initial state as {valuation key: value}.
"""
import json
import sys

import stormpy
from stormpy import environments as envs


def environment():
    """Sound solver environment with an absolute precision of 1e-12."""
    env = envs.sound()
    for solver in (env.solver().min_max(), env.solver().native()):
        solver.precision = stormpy.Rational("1e-12")
        solver.relative_termination_criterion = False
    return env


def key(model, s):
    """A state's valuation as `a=1,b=true,…`, variables sorted by name."""
    vals = json.loads(str(model.state_valuations.to_json(s)))
    return ",".join(f"{n}={str(v).lower() if isinstance(v, bool) else v}" for n, v in sorted(vals.items()))


def detail(model):
    """Per state (by valuation key): its choices in Storm's order, each as
    [sorted choice labels, sorted [target key, value]]."""
    tm = model.transition_matrix
    keys = [key(model, s) for s in range(model.nr_states)]
    out = {}
    for s in range(model.nr_states):
        choices = []
        for c in range(tm.get_row_group_start(s), tm.get_row_group_end(s)):
            labels = sorted(model.choice_labeling.get_labels_of_choice(c)) if model.has_choice_labeling() else []
            entries = sorted([keys[e.column], e.value] for e in tm.get_row(c))
            choices.append([labels, entries])
        out[keys[s]] = choices
    return out


def run(job):
    prog = stormpy.parse_prism_program(job["path"], prism_compatibility=job.get("compat", False))
    if job.get("consts"):
        prog, _ = stormpy.instantiate_constants(prog, job["consts"])
    opts = stormpy.BuilderOptions(build_full=True)
    opts.set_apply_maximal_progress_assumption(job.get("mp", False))
    model = stormpy.build_model[float](prog, options=opts)
    labels = {l: model.labeling.get_states(l).get_number_of_set_bits() for l in sorted(model.labeling.get_labels())}
    out = {
        "path": job["path"],
        "type": str(model.model_type).split(".")[-1],
        "states": model.nr_states,
        "choices": model.nr_choices,
        "transitions": model.nr_transitions,
        "initial": len(model.initial_states),
        "labels": labels,
        "values": [],
    }
    if job.get("detail"):
        out["detail"] = detail(model)
    props = [stormpy.parse_properties(p, prog)[0] for p in job.get("props", [])]
    if props:
        # Built for the properties, so that expressions in them become labels.
        popts = stormpy.BuilderOptions([p.get_raw_formula() for p in props])
        popts.set_build_state_valuations(True)
        pmodel = stormpy.build_model[float](prog, options=popts)
        env = environment()
        if job.get("per_initial"):
            out["per_initial"] = []
        for prop in props:
            res = stormpy.model_checking(pmodel, prop, environment=env)
            out["values"].append(res.get_value(pmodel.initial_states[0]))
            if job.get("per_initial"):
                out["per_initial"].append({key(pmodel, s): res.get_value(s) for s in pmodel.initial_states})
    return out


def main():
    jobs = json.load(sys.stdin)
    for job in jobs:
        try:
            out = run(job)
        except Exception as e:  # noqa: BLE001 - the error text is the answer
            out = {"path": job["path"], "error": str(e)}
        print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
