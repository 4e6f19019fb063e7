#!/bin/bash
# ctest: RUN_SERIAL (the image on the real-time clock: a shared CPU makes it miss ticks)
# The clay closed loop through the product (docs/clay.md), run as `make run` runs it
# (host_tools/demo.sh): the sim-board image renders scenes/clay.toml's clay wall over a
# pseudo-terminal link while scenarios/clay_dent.toml presses the finger, and
# `hapticctl stream clay:scenes/clay_dent.toml` runs the NURBS clay on the telemetry and streams
# its surface back. Checks: the demo runs; the scene is admitted; the firmware renders the
# clay's surface; the PNG is written; the image stays ACTIVE; a press below the yield force
# leaves no dent, one above leaves a dent of (finger depth - F_y / K) and the force stays near
# F_y while the surface moves.
set -u
cd "$EXO_ROOT"
img="$EXO_BUILD/exohaptics"; ctl="$EXO_HOST_BUILD/hapticctl"
# CLAY_KEEP=DIR keeps the run's files (telemetry, PNG, image output) in DIR.
if [ -n "${CLAY_KEEP:-}" ]; then tmp=$CLAY_KEEP; mkdir -p "$tmp"; else tmp=$(mktemp -d); fi
trap '[ -n "${CLAY_KEEP:-}" ] || rm -rf "$tmp"' EXIT
. "${EXO_ROOT:-$(dirname "$0")/../..}/tests/support/check.sh"

# --stall-ms 1000: no real-time priority on a shared CPU (tests/support/integ.py says why).
DEMO_OUT="$tmp" sh host_tools/demo.sh "$img" "$ctl" --stall-ms 1000 >"$tmp/demo.out" 2>&1
rc=$?
check "the demo ran (rc=$rc)" '[ $rc = 0 ]'
[ $rc = 0 ] || cat "$tmp/demo.out"
check "the clay scene is admitted" 'grep -q "clay.toml: admitted" "$tmp/demo.out"'
check "hapticctl streamed the clay" 'grep -q "^stream clay:.*telemetry samples" "$tmp/stream.out"'
check "the PNG was written" '[ "$(head -c 4 "$tmp/clay_dent.png" 2>/dev/null | tail -c 3)" = PNG ]'
check "the telemetry was plotted" 'grep -q "^plot: .*telemetry.png (.* rows, 3 panels" "$tmp/demo.out"'
cp "$tmp/telemetry.csv" "$tmp/tel.csv" 2>/dev/null || : >"$tmp/tel.csv"

# The press must not end in SAFE_STOP: the exoskeleton keeps the coil in the PSDs' range through
# the plastic flow (the firm press moves at the hand's pace, scenarios/clay_dent.toml).
late=$(awk -F, 'NR > 1 && $0 ~ /SAFE_STOP/ { print $1 " s, fault bits " $NF; exit }' "$tmp/tel.csv")
check "the image stayed ACTIVE through the press ${late:+(left at $late)}" '[ -z "$late" ]'

# The scene's surface and side: sign +1 when the clay is below its surface, -1 above; the
# finger's depth into the clay is sign * (surface - finger).
s_scene=$(sed -n 's/^pos_m *= *\([-0-9.e]*\).*/\1/p' scenes/clay.toml | head -1)
sign=1; grep -q '^side *= *"above"' scenes/clay.toml && sign=-1
fy_over_k=$(awk -F'= *' '/^yield_force_n/ { f = $2 } /^k_npm/ { k = $2 } END { print f / k }' scenes/clay.toml)
# Columns by name: finger, surface, actual force.
col() { head -1 "$tmp/tel.csv" | tr ',' '\n' | grep -nx "$1" | cut -d: -f1; }
cf=$(col finger_pos_m); cs=$(col surface_pos_m); cF=$(col force_act_n)
check "telemetry has finger, surface and force columns" '[ -n "$cf" ] && [ -n "$cs" ] && [ -n "$cF" ]'
# Per row, in the clay's frame: depth of the finger and of the surface below the rest surface.
stats=$(awk -F, -v f="$cf" -v s="$cs" -v F="$cF" -v g="$sign" -v s0="$s_scene" '
  NR > 1 { n++; fd = g * (s0 - $f); sd = g * (s0 - $s); if (fd > fdmax) fdmax = fd; if (sd > sdmax) sdmax = sd;
    if (n == 1) first = sd; last = sd; a = ($F < 0 ? -$F : $F);
    if (n > 1 && sd > prev + 1e-6) { np++; fs += a } prev = sd }
  END { printf "%d %.6f %.6f %.6f %.6f %d %.4f\n", n, first, fdmax, sdmax, last, np, (np ? fs / np : 0) }' "$tmp/tel.csv")
read -r rows first fdmax sdmax last np fmean <<<"$stats"
echo "telemetry: $rows rows; into the clay: finger at most $fdmax m, surface at first $first m, final $last m; $np rows with the surface moving, mean force there $fmean N"
check "telemetry rows" '[ "$rows" -gt 100 ]'
check "the firmware renders the clay's surface (scene pos_m $s_scene m)" 'awk "BEGIN { exit !($first < 1e-4 && $first > -1e-4) }"'

if awk "BEGIN { exit !($fdmax < 0.0005) }"; then
  echo "NOTE: the finger never reached the clay ($fdmax m in): dent checks skipped"
else
  expected=$(awk "BEGIN { d = $fdmax - $fy_over_k; print (d > 0 ? d : 0) }")
  echo "dent $last m, expected $expected m (finger depth - F_y / K = $fdmax - $fy_over_k)"
  check "the dent has the expected depth (0.5 mm)" 'awk "BEGIN { d = $last - $expected; exit !(d < 0.0005 && d > -0.0005) }"'
  # The rendered surface yields locally between stream updates (the firmware's clay law) and each
  # update replaces it with the graphics side's, which never moves back up: the rendered surface
  # may come back by the flow of one update period (7 mm/s / 50 Hz = 0.14 mm), not more.
  check "the surface never came back up (deepest $sdmax m, final $last m)" 'awk "BEGIN { exit !($last >= $sdmax - 0.0003) }"'
  if awk "BEGIN { exit !($expected > 0.001) }"; then
    check "the force stays near F_y while deforming (mean $fmean N)" 'awk "BEGIN { exit !($fmean > 2.4 && $fmean < 3.6) }"'
  fi
fi
finish
