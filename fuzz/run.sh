#!/usr/bin/env bash
# fuzz/run.sh TARGET SECONDS [extra libFuzzer options]: one libFuzzer worker on TARGET
# for SECONDS, with ASan and debug assertions (overflow checks), the target's dictionary,
# a 3 s per-input timeout (ASan and debug assertions run 2–3× slower than release: a
# timeout found is timed again in release with `cargo run --release --example run_one --
# TARGET FILE`, and is a hang when it takes over 1 s there) and a 2 GB memory limit.
# New inputs go to fuzz/work/TARGET (not committed); the committed seeds in fuzz/corpus/TARGET are read only; crashes,
# timeouts and OOMs land in fuzz/artifacts/TARGET/. Needs `cargo +nightly` and
# `cargo fuzz` (cargo install cargo-fuzz). Prints the executions and the final coverage.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
target=${1:?usage: fuzz/run.sh TARGET SECONDS}
seconds=${2:?usage: fuzz/run.sh TARGET SECONDS}
shift 2
case $target in
  ltl|det|invariant) dict=ltl ;;
  toml_model|toml_structured) dict=toml ;;
  prism|prism_structured) dict=prism ;;
  drn) dict=drn ;;
  umb|umb_structured) dict=umb ;;
  explicit) dict=explicit ;;
  hoa|hoa_structured) dict=hoa ;;
  policy) dict=policy ;;
  *) echo "unknown target $target" >&2; exit 2 ;;
esac
mkdir -p "$here/work/$target" "$here/artifacts/$target"
cd "$here"
log="$here/work/$target.log"
set +e
nice cargo +nightly fuzz run --features libfuzzer --debug-assertions "$target" \
  "work/$target" "corpus/$target" -- \
  -max_total_time="$seconds" -max_len=65536 -timeout=3 -rss_limit_mb=2048 \
  -malloc_limit_mb=2048 -dict="dict/$dict.dict" -artifact_prefix="artifacts/$target/" \
  -print_final_stats=1 "$@" >"$log" 2>&1
rc=$?
set -e
last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
execs=$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}' || true)
echo "$target: rc=$rc executions=${execs:-?} last: ${last:-none}"
ls "artifacts/$target" 2>/dev/null | sed "s|^|  artifact: artifacts/$target/|"
exit $rc
