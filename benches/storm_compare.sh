#!/usr/bin/env bash
# kobuchi versus Storm on the same reachable problems (not a test; prints figures).
#
#   benches/storm_compare.sh [N ...] [-- explicit|compact]   (default: 20 30 40, explicit)
#
# For each N: robotN at K = 3N with det(B,K) of φ_ex. Writes robotN as a model file and
# exports the reachable product from kobuchi, either
#   explicit: PRISM's explicit files (.tra/.lab), converted to Storm's dialect in a
#             separate, unmeasured process, which Storm then reads, or
#   compact:  the PRISM language with the automaton as formulas (Storm builds the
#             product itself; its parser needs a deep stack, and on robot40 K = 120 the
#             build took 1 476 s and then failed);
# then times, each in its own process with its peak RSS (/usr/bin/time):
#   Storm:   build + Pr_max [G !"acc"] (sparse engine, stormpy),
#   kobuchi: `check --product reachable --format json` (product, W, W_p, Pr_max, risk,
#            the policy of every reachable state, written to a file),
#   library: examples/scale_check (the same analysis through the library, no report),
# and prints one table: wall time, CPU (user) time and peak memory of each, and kobuchi's
# ratios to Storm (wall and user: on a loaded machine the user times are the steadier).
# Uses .venv/bin/python with stormpy (the venv that .ci/run makes); PYTHON overrides it.
set -euo pipefail
SIZES=()
FORM=explicit
while [ $# -gt 0 ]; do
  case "$1" in
    --) FORM=${2:-explicit}; shift $#;;
    *) SIZES+=("$1"); shift;;
  esac
done
[ ${#SIZES[@]} -gt 0 ] || SIZES=(20 30 40)
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PY=${PYTHON:-$ROOT/.venv/bin/python}
KOBUCHI=${KOBUCHI:-$ROOT/target/release/kobuchi}
[ -x "$KOBUCHI" ] || (cd "$ROOT" && cargo build --release --bin kobuchi)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
cat > "$TMP/storm.py" <<'PY'
import sys, time, stormpy
files = {"tra": sys.argv[1] + ".tra.storm", "lab": sys.argv[1] + ".lab.storm"}
t0 = time.perf_counter()
if sys.argv[1].endswith(".prism"):
    prog = stormpy.parse_prism_program(sys.argv[1])
    prop = stormpy.parse_properties('Pmax=? [ G !"acc" ]', prog)
    model = stormpy.build_model[float](prog, prop)
else:
    prop = stormpy.parse_properties('Pmax=? [ G !"acc" ]')
    model = stormpy.build_model_from_explicit(files["tra"], files["lab"])
t1 = time.perf_counter()
res = stormpy.model_checking(model, prop[0])
t2 = time.perf_counter()
init = model.initial_states[0]
print(f"storm_build {t1 - t0:.3f} s, storm_check {t2 - t1:.3f} s, states {model.nr_states}, "
      f"transitions {model.nr_transitions}, pmax {res.get_value(init):.9f}")
PY

cat > "$TMP/convert.py" <<'PY'
import os, sys
sys.path.insert(0, os.environ["ORACLE_DIR"])
import storm_batch
storm_batch.storm_explicit({"tra": sys.argv[1] + ".tra", "lab": sys.argv[1] + ".lab"})
PY

ulimit -s unlimited 2>/dev/null || true  # Storm's PRISM parser recurses deeply on the compact form
export ORACLE_DIR=$ROOT/tests/oracle
measure() { # prints "<wall s> <peak MB> <user s>" of the command, its stdout to $TMP/out
  /usr/bin/time -f "%e %M %U" -o "$TMP/time" "$@" > "$TMP/out"
  awk '{ printf "%s %.1f %s\n", $1, $2 / 1024, $3 }' "$TMP/time"
}
EXAMPLE=${EXAMPLE:-$ROOT/target/release/examples/scale_check}
[ -x "$EXAMPLE" ] || (cd "$ROOT" && cargo build --release --example scale_check)
ROWS=()
LOAD0=$(cut -d' ' -f1-3 /proc/loadavg)
for N in "${SIZES[@]}"; do
K=$((3 * N))
M=$(( (N + 1) / 2 ))
cat > "$TMP/robot$N.toml" <<TOML
name = "robot$N"
[grid]
size = $N
initial = "($N,$N)"
labels = { a = ["(1,1)"], b = ["($N,1)"], c = ["($M,$N)", "($N,$M)"] }
dwell = { dist = "exponential", base = 1.0, slope = 10.0 }
[spec]
formula = "G F a & G F b & G !c"
k = $K
risk = { measure = "mean+std", lambda = 1.0 }
gamma_r = 0.9
TOML
# The reachable products here are within the default limit; lift it for larger N.
export KOBUCHI_MAX_TRANSITIONS=4294967295
if [ "$FORM" = compact ]; then
  "$KOBUCHI" export --what product --product reachable --compact --to prism "$TMP/robot$N.toml" -o "$TMP/p.prism"
  INPUT="$TMP/p.prism"
else
  "$KOBUCHI" export --what product --product reachable --to explicit "$TMP/robot$N.toml" -o "$TMP/p"
  "$PY" "$TMP/convert.py" "$TMP/p"
  rm -f "$TMP/p.tra" "$TMP/p.lab"
  INPUT="$TMP/p"
fi
read -r S_WALL S_MB S_USER < <(measure "$PY" "$TMP/storm.py" "$INPUT")
S_OUT=$(cat "$TMP/out")
rm -f "$TMP"/p.*
read -r K_WALL K_MB K_USER < <(measure "$KOBUCHI" check --product reachable --format json -o "$TMP/r.json" "$TMP/robot$N.toml")
K_PMAX=$("$PY" -c 'import json,sys; print(json.load(open(sys.argv[1]))["initial"]["sat_prob"])' "$TMP/r.json")
rm -f "$TMP/r.json"
read -r L_WALL L_MB L_USER < <(measure "$EXAMPLE" "$N" "$K")
L_OUT=$(grep "^robot" "$TMP/out")
echo "robot$N K=$K"
echo "  storm:   $S_OUT; process wall ${S_WALL} s, user ${S_USER} s, peak ${S_MB} MB"
echo "  kobuchi: check --product reachable wall ${K_WALL} s, user ${K_USER} s, peak ${K_MB} MB, sat_prob $K_PMAX"
echo "  library: examples/scale_check wall ${L_WALL} s, user ${L_USER} s, peak ${L_MB} MB"
echo "    $L_OUT"
STATES=$(echo "$S_OUT" | sed -n 's/.*states \([0-9]*\),.*/\1/p')
ROWS+=("$(awk -v n="$N" -v st="$STATES" -v kw="$K_WALL" -v sw="$S_WALL" -v km="$K_MB" -v sm="$S_MB" -v lw="$L_WALL" -v lm="$L_MB" \
  -v ku="$K_USER" -v su="$S_USER" -v lu="$L_USER" \
  'BEGIN { printf "| %s (%s) | %.2f s (user %.2f), %.0f MB | %.2f s (user %.2f), %.0f MB | %.2f s (user %.2f), %.0f MB | %.3f | %.3f | %.3f | %.3f |", n, st, kw, ku, km, lw, lu, lm, sw, su, sm, kw / sw, ku / su, km / sm, lw / sw }')")
done
echo
echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg) (at the end; $LOAD0 at the start)"
echo "| N (reachable states) | kobuchi check | library path | Storm build+Pmax | time ratio (wall) | time ratio (user) | memory ratio | library time ratio (wall) |"
echo "|---|---|---|---|---|---|---|---|"
printf '%s\n' "${ROWS[@]}"
