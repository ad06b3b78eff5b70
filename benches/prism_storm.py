"""kobuchi against Storm on PRISM models of 10^5-10^6 states, side by side in one run.

Usage (from the repository root, after `cargo build --release --bin kobuchi --example
prism_build`):

    .venv/bin/python benches/prism_storm.py [--base OLD_KOBUCHI] [--cases a,b,...]

Cases are stormpy's example files (QVBS / PRISM case studies) at constants giving
10^5-10^6 states. Every measurement is its own process under /usr/bin/time (CPU user
seconds, wall seconds, peak RSS of that process alone):

  k-build   examples/prism_build FILE CONSTS: the PRISM build as `check` and `export`
            load it (valuations, labels, rewards);
  s-build   Storm's sparse builder (stormpy in a child process: parse, constants,
            build_model with all labels and rewards);
  k-check   kobuchi check FILE --const C --spec SPEC -k 1 --product reachable
            --format json (the report written to a temporary file);
  s-check   Storm: parse, build the model for the property, Pmax=? [SPEC] (P=? for a
            DTMC);
  with --base OLD (an older kobuchi binary), also `export --to drn` and `check` by the
  old and the new binary (before/after on the same cases in the same run).

Prints one table: states, transitions, user time / wall / peak MB of each, and the
ratios kobuchi / Storm (user time and memory). The machine's load average is printed
first: the figures are CPU (user) times because the machine may be shared.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
KOBUCHI = os.environ.get("KOBUCHI", os.path.join(ROOT, "target", "release", "kobuchi"))
BUILD = os.environ.get(
    "PRISM_BUILD", os.path.join(ROOT, "target", "release", "examples", "prism_build")
)

# name, file under stormpy's examples, constants, LTL spec over a label (kobuchi syntax).
CASES = [
    ("brp", "dtmc/brp.pm", "N=1024,MAX=10", 'G !"target"'),
    ("firewire", "mdp/firewire.nm", "delay=36,fast=0.5", 'G !"elected"'),
    ("wlan", "mdp/wlan0_collide.nm", "COL=2,TRANS_TIME_MAX=3150", 'G !"twoCollisions"'),
    ("wlan-big", "mdp/wlan0_collide.nm", "COL=2,TRANS_TIME_MAX=10000", 'G !"twoCollisions"'),
]

STORM_CHILD = r"""
import sys, time, stormpy
path, consts, prop = sys.argv[1], sys.argv[2], sys.argv[3]
t0 = time.perf_counter()
prog = stormpy.parse_prism_program(path)
if consts:
    prog, _ = stormpy.instantiate_constants(prog, consts)
if prop:
    if str(prog.model_type).endswith("DTMC"):
        prop = prop.replace("Pmax=?", "P=?")
    props = stormpy.parse_properties(prop, prog)
    model = stormpy.build_model[float](prog, props)
    t1 = time.perf_counter()
    res = stormpy.model_checking(model, props[0])
    t2 = time.perf_counter()
    v = res.get_value(model.initial_states[0])
    print(f"states {model.nr_states} transitions {model.nr_transitions} build {t1 - t0:.3f} check {t2 - t1:.3f} value {v!r}")
else:
    model = stormpy.build_model[float](prog)
    t1 = time.perf_counter()
    print(f"states {model.nr_states} transitions {model.nr_transitions} build {t1 - t0:.3f}")
"""


def examples_dir():
    import stormpy  # noqa: F401  (only for its location)

    return os.path.join(os.path.dirname(stormpy.__file__), "examples", "files")


def timed(cmd):
    """Runs `cmd` under /usr/bin/time; returns (stdout, user s, wall s, peak MB)."""
    with tempfile.NamedTemporaryFile("r", suffix=".time") as tf:
        p = subprocess.run(
            ["/usr/bin/time", "-o", tf.name, "-f", "%U %e %M"] + cmd,
            capture_output=True,
            text=True,
        )
        if p.returncode != 0:
            sys.exit(f"failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr[-2000:]}")
        user, wall, kb = tf.read().split()[-3:]
    return p.stdout, float(user), float(wall), float(kb) / 1024.0


def field(out, name):
    m = re.search(rf"{name} (\S+)", out)
    return m.group(1) if m else "?"


def storm_spec(spec):
    return f"Pmax=? [{spec}]"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", help="an older kobuchi binary to compare with (before/after)")
    ap.add_argument("--cases", help="comma-separated case names (default: all)")
    a = ap.parse_args()
    d = examples_dir()
    cases = [c for c in CASES if not a.cases or c[0] in a.cases.split(",")]
    print(f"load average {os.getloadavg()}, {os.cpu_count()} cores", flush=True)
    rows = []
    for name, rel, consts, spec in cases:
        path = os.path.join(d, rel)
        r = {"name": name, "consts": consts}
        out, *r["kb"] = timed([BUILD, path, consts])
        r["states"], r["trans"] = field(out, "states"), field(out, "transitions")
        out, *r["sb"] = timed([sys.executable, "-c", STORM_CHILD, path, consts, ""])
        if (field(out, "states"), field(out, "transitions")) != (r["states"], r["trans"]):
            print(f"  {name}: Storm has {out.strip()}, kobuchi {r['states']}/{r['trans']}")
        with tempfile.TemporaryDirectory() as tmp:
            check = ["check", path, "--const", consts, "--spec", spec, "-k", "1",
                     "--product", "reachable", "--format", "json", "-o", os.path.join(tmp, "r.json")]
            _, *r["kc"] = timed([KOBUCHI] + check)
            out, *r["sc"] = timed([sys.executable, "-c", STORM_CHILD, path, consts, storm_spec(spec)])
            r["storm_value"] = field(out, "value")
            if a.base:
                export = ["export", path, "--const", consts, "--to", "drn", "-o"]
                _, *r["ke_old"] = timed([a.base] + export + [os.path.join(tmp, "old.drn")])
                _, *r["ke_new"] = timed([KOBUCHI] + export + [os.path.join(tmp, "new.drn")])
                _, *r["kc_old"] = timed([a.base] + check)
                with open(os.path.join(tmp, "old.drn"), "rb") as f1, open(os.path.join(tmp, "new.drn"), "rb") as f2:
                    r["same_drn"] = f1.read() == f2.read()
        rows.append(r)
        show(r, flush=True)
    print()
    table(rows, a.base is not None)


def fmt(t):
    user, wall, mb = t
    return f"{user:.2f} s / {wall:.2f} s / {mb:.0f} MB"


def show(r, flush):
    print(f"{r['name']} [{r['consts']}]: {r['states']} states, {r['trans']} transitions", flush=flush)
    for k, label in [("kb", "kobuchi build"), ("sb", "Storm build"), ("kc", "kobuchi check"),
                     ("sc", "Storm build+Pmax"), ("ke_old", "old export drn"),
                     ("ke_new", "new export drn"), ("kc_old", "old check")]:
        if k in r:
            print(f"  {label:<18} {fmt(r[k])}", flush=flush)


def table(rows, base):
    print("| case | states | transitions | kobuchi build (user, MB) | Storm build (user, MB) "
          "| build time ratio | build memory ratio | kobuchi check (user) | Storm build+Pmax (user) | check time ratio |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        kb, sb, kc, sc = r["kb"], r["sb"], r["kc"], r["sc"]
        print(f"| {r['name']} | {r['states']} | {r['trans']} | {kb[0]:.2f} s, {kb[2]:.0f} MB "
              f"| {sb[0]:.2f} s, {sb[2]:.0f} MB | {kb[0] / sb[0]:.2f} | {kb[2] / sb[2]:.2f} "
              f"| {kc[0]:.2f} s, {kc[2]:.0f} MB | {sc[0]:.2f} s, {sc[2]:.0f} MB | {kc[0] / sc[0]:.2f} |")
    if base:
        print()
        print("| case | export drn before (user, MB) | after | ratio | check before (user, MB) | after | ratio | DRN identical |")
        print("|---|---|---|---|---|---|---|---|")
        for r in rows:
            eo, en, co, cn = r["ke_old"], r["ke_new"], r["kc_old"], r["kc"]
            print(f"| {r['name']} | {eo[0]:.2f} s, {eo[2]:.0f} MB | {en[0]:.2f} s, {en[2]:.0f} MB "
                  f"| {en[0] / eo[0]:.2f} | {co[0]:.2f} s, {co[2]:.0f} MB | {cn[0]:.2f} s, {cn[2]:.0f} MB "
                  f"| {cn[0] / co[0]:.2f} | {r['same_drn']} |")


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"\n(total {time.perf_counter() - t0:.0f} s)")
