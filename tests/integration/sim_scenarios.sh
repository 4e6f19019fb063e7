#!/bin/bash
# The sim-board image end to end: one scenario run twice gives bit-identical telemetry and plant
# logs; another seed changes them; the scripted operator starts the run; a broken scenario is
# refused with file, line and field.
set -u
cd "$EXO_ROOT"
img="$EXO_BUILD/exohaptics"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
. "${EXO_ROOT:-$(dirname "$0")/../..}/tests/support/check.sh"

if [ "${EXO_BOARD:-sim}" != sim ]; then echo "skip: board ${EXO_BOARD} is not sim"; exit 0; fi

run() {  # run NAME SCENARIO [args]: lockstep, both logs
  local n=$1 sc=$2; shift 2
  "$img" --lockstep --duration 3 --scenario "$sc" --log "$tmp/$n.tl.csv" --plant-log "$tmp/$n.pl.csv" "$@" >"$tmp/$n.out" 2>&1
}
run a scenarios/wall_push.toml; ra=$?
run b scenarios/wall_push.toml; rb=$?
run c scenarios/wall_push.toml --seed 99; rc=$?
check "runs succeed" '[ $ra = 0 ] && [ $rb = 0 ] && [ $rc = 0 ]'
check "telemetry logs bit-identical" 'cmp -s "$tmp/a.tl.csv" "$tmp/b.tl.csv"'
check "plant logs bit-identical" 'cmp -s "$tmp/a.pl.csv" "$tmp/b.pl.csv"'
check "another seed, another plant log" '! cmp -s "$tmp/a.pl.csv" "$tmp/c.pl.csv"'
check "telemetry: header with units and 300 rows" '[ "$(head -1 "$tmp/a.tl.csv" | cut -d, -f1-3)" = "tick,time_s,finger_pos_m" ] && [ "$(wc -l < "$tmp/a.tl.csv")" = 301 ]'
check "plant log: 100 Hz rows over 3 s" '[ "$(wc -l < "$tmp/a.pl.csv")" = 301 ]'
check "no allocation after start" 'grep -q "allocations after start 0" "$tmp/a.out"'
# The scenario's scripted operator starts the run (start_s = 0): ACTIVE from the first row.
st=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "supervisor_state") c = i } NR == 2 { print $c }' "$tmp/a.tl.csv")
check "ACTIVE from the start (state $st)" '[ "$st" = 2 ]'
# What each shipped scenario shows (the wall felt, each fault injected at 1 s): scenarios_expect.py.

printf '[plant.coil]\nturns = "many"\n' > "$tmp/bad.toml"
"$img" --lockstep --duration 1 --scenario "$tmp/bad.toml" >"$tmp/bad.out" 2>&1; r=$?
check "a bad scenario is refused" '[ $r != 0 ]'
check "the refusal names file, line and field" 'grep -q "bad.toml:2:9: coil.turns: expected a number" "$tmp/bad.out"'

finish
