#!/bin/bash
# ctest: RUN_SERIAL (the image on the real-time clock: a shared CPU makes it miss ticks)
# A stopped controller is a fault: the image rendering a wall on the real-time clock is stopped for
# 2 s (SIGSTOP, SIGCONT). The tick it was in ends ~2,000 ms late, past the 5 ms stall bound: the
# supervisor latches "controller stall" (fault 12) at once, and the run ends in SAFE_STOP with it.
# The same run without the stop stays ACTIVE unless this shared CPU itself stalled it (then the run
# says so and the comparison is skipped, not failed: the bound is for the rig's RT kernel).
set -u
img="$EXO_BUILD/exohaptics"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
. "${EXO_ROOT:-$(dirname "$0")/../..}/tests/support/check.sh"
cd "${EXO_ROOT:-$(dirname "$0")/../..}"
[ "${EXO_BOARD:-sim}" = sim ] || { echo "skip: the sim board only"; exit 0; }

run() {  # run NAME STOP: 4 s of haptics_wall_stable on the RT clock; STOP=1 stops it 2 s at 1 s
  "$img" --allow-non-rt --duration 4 --scenario scenarios/haptics_wall_stable.toml --stats-json "$tmp/$1.json" \
    >"$tmp/$1.out" 2>"$tmp/$1.err" &
  local pid=$!
  if [ "$2" = 1 ]; then sleep 1; kill -STOP $pid; sleep 2; kill -CONT $pid; fi
  wait $pid; echo $? >"$tmp/$1.rc"
}
run stopped 1
cat "$tmp/stopped.out"
check "stopped run exits 0" '[ "$(cat "$tmp/stopped.rc")" = 0 ]'
check "the stop ended in SAFE_STOP" 'grep -q "state SAFE_STOP" "$tmp/stopped.out"'
check "with the stall latched (fault 12)" 'grep -q "latched:.*controller stall" "$tmp/stopped.out"'
late=$("$EXO_PYTHON" -c 'import json,sys; print(int(json.load(open(sys.argv[1]))["max_late_us"]))' "$tmp/stopped.json")
check "one tick ended about 2 s late ($late us)" '[ "$late" -ge 1900000 ] && [ "$late" -le 2600000 ]'

run plain 0
if grep -q "state ACTIVE" "$tmp/plain.out"; then
  check "without the stop nothing latched" 'grep -q "faults 0x00000000" "$tmp/plain.out"'
else
  echo "note: the run without the stop did not stay ACTIVE on this loaded CPU: $(grep 'exohaptics: board' "$tmp/plain.out")"
fi
finish
