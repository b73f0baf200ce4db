#!/usr/bin/env bash
# Plan digests: one line per run, "<variant/schedule> <seed> <rc> <sha256 of the hcsp-plan/2 JSON>",
# to show that a change keeps every plan (run it before and after with the two binaries and
# diff the outputs; the JSON holds no timings, so equal digests mean the same plan bit for bit).
#
#   tools/plan_digests.sh target/release/refine /tmp/before > before.txt
#
# Full refinement on Fig. 1 seeds 1-25, then MERGE 1&2 and the synchronous schedule on seeds 1-10
# (30 s limit: a merge12 run near the limit may end either way on a loaded machine; its plan,
# when found, is the same). Write both output directories at the same depth: the JSON names the
# robots' URDF files relative to itself.
set -uo pipefail
BIN=${1:?usage: plan_digests.sh REFINE_BINARY OUT_DIR [SEEDS]}
OUT=${2:?usage: plan_digests.sh REFINE_BINARY OUT_DIR [SEEDS]}
SEEDS=${3:-25}
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BIN="$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
cd "$ROOT"
run() { # name seed args...
  local name=$1 seed=$2; shift 2
  local json="$OUT/$name-$seed.json"
  rm -f "$json"
  "$BIN" solve fixtures/fig1.ron --seed "$seed" --json "$json" "$@" > "$OUT/$name-$seed.out" 2>&1
  local rc=$?
  local digest=-
  [ -f "$json" ] && digest=$(sha256sum < "$json" | cut -c1-16)
  echo "$name $seed rc=$rc $digest"
}
for s in $(seq 1 "$SEEDS"); do run full "$s"; done
for s in $(seq 1 $(( SEEDS < 10 ? SEEDS : 10 ))); do run merge12 "$s" --variant merge12 --time-limit 30; done
for s in $(seq 1 $(( SEEDS < 10 ? SEEDS : 10 ))); do run sync "$s" --schedule sync --time-limit 30; done
