#!/bin/bash
# The clay closed loop (docs/clay.md): the sim-board image renders scenes/clay.toml's clay wall
# over a pseudo-terminal link while scenarios/clay_dent.toml presses the finger, and
# `hapticctl stream clay:FILE` runs the NURBS clay on the telemetry and streams its surface back.
# Checks: the clay source is built into hapticctl and streams; the firmware receives the clay's
# surface (the scene's pos_m at rest); the PNG is written. Positions are checked in the clay's
# frame (solid below): a scene with side = "above" is mirrored, as the clay model does. When the finger reaches the clay: a press below
# the yield force leaves no dent, one above leaves a dent of (finger depth - F_y / K) and the
# force stays near F_y while the surface moves.
set -u
cd "$EXO_ROOT"
img="$EXO_BUILD/exohaptics"; ctl="$EXO_HOST_BUILD/hapticctl"
tmp=$(mktemp -d); pid=""
trap '[ -n "$pid" ] && kill "$pid" 2>/dev/null; rm -rf "$tmp"' EXIT
fail=0; pass=0
check() { if eval "$2"; then pass=$((pass+1)); else echo "FAIL: $1"; fail=$((fail+1)); fi; }

if ! "$ctl" help | grep -q "^  stream"; then
  echo "SKIP: this hapticctl has no stream command yet"; exit 0
fi
cat >"$tmp/clay.toml" <<TOML
[clay]
scene = "$EXO_ROOT/scenes/clay.toml"
rate_hz = 50.0
png = "$tmp/clay.png"
TOML

"$img" --allow-non-rt --duration 12 --link pty --scenario scenarios/clay_dent.toml >"$tmp/image.out" 2>"$tmp/image.err" &
pid=$!
path=""
for _ in $(seq 50); do
  path=$(sed -n 's/.*link pty \([^ ]*\).*/\1/p' "$tmp/image.out")
  [ -n "$path" ] && break
  sleep 0.1
done
check "the image opened its pty" '[ -n "$path" ]'
[ -n "$path" ] || { cat "$tmp/image.err"; echo "$pass passed, $fail failed"; exit 1; }
link="serial:$path"
"$ctl" --link "$link" push scenes/clay.toml >"$tmp/push.out" 2>&1
check "the clay scene is admitted" 'grep -q admitted "$tmp/push.out"'
"$ctl" --link "$link" nmt start >/dev/null 2>&1
"$ctl" --link "$link" stream "clay:$tmp/clay.toml" --rate 100 --duration 9 --csv "$tmp/tel.csv" >"$tmp/stream.out" 2>&1
rc=$?
check "hapticctl stream clay ran (rc=$rc)" '[ $rc = 0 ] && ! grep -q "not built" "$tmp/stream.out"'
kill -INT "$pid" 2>/dev/null; wait "$pid" 2>/dev/null; pid=""
check "the PNG was written" '[ "$(head -c 4 "$tmp/clay.png" | tail -c 3)" = PNG ]'

# The scene's surface and side (scenes/clay.toml); m mirrors an "above" clay into the clay-below frame.
pos=$(sed -n 's/^pos_m *= *\([-0-9.e]*\).*/\1/p' scenes/clay.toml | head -1)
m=$(grep -q '^side *= *"above"' scenes/clay.toml && echo -1 || echo 1)
rest=$(awk "BEGIN { print $m * $pos }")
# Columns by name: finger, surface, actual force.
col() { head -1 "$tmp/tel.csv" | tr ',' '\n' | grep -nx "$1" | cut -d: -f1; }
cf=$(col finger_pos_m); cs=$(col surface_pos_m); cF=$(col force_act_n)
check "telemetry has finger, surface and force columns" '[ -n "$cf" ] && [ -n "$cs" ] && [ -n "$cF" ]'
stats=$(awk -F, -v f="$cf" -v s="$cs" -v F="$cF" -v m="$m" '
  NR > 1 { $f = m * $f; $s = m * $s; $F = m * $F }
  NR == 2 { s0 = $s } NR > 1 { n++; if (n == 1 || $f < fmin) fmin = $f; if (n == 1 || $s < smin) smin = $s; last = $s;
    if (NR > 2 && $s < prev - 1e-6) { np++; fs += $F } prev = $s }
  END { printf "%d %.6f %.6f %.6f %.6f %d %.4f\n", n, s0, fmin, smin, last, np, (np ? fs / np : 0) }' "$tmp/tel.csv")
read -r rows s0 fmin smin last np fmean <<<"$stats"
echo "telemetry: $rows rows, surface at start $s0 m, lowest finger $fmin m, final surface $last m, $np moving rows, mean force there $fmean N"
check "telemetry rows" '[ "$rows" -gt 100 ]'
check "the firmware renders the clay's surface ($rest m)" 'awk "BEGIN { exit !($s0 > $rest - 1e-4 && $s0 < $rest + 1e-4) }"'

if awk "BEGIN { exit !($fmin > $rest - 0.0005) }"; then
  echo "NOTE: the finger never reached the clay (lowest $fmin m): dent checks skipped"
else
  # Yield depth F_y / K = 3 N / 2000 N/m = 1.5 mm (scenes/clay.toml).
  expected=$(awk "BEGIN { d = ($rest - $fmin) - 0.0015; print (d > 0 ? d : 0) }")
  dent=$(awk "BEGIN { print $rest - $last }")
  echo "dent $dent m, expected $expected m"
  check "the dent has the expected depth (0.5 mm)" 'awk "BEGIN { d = $dent - $expected; exit !(d < 0.0005 && d > -0.0005) }"'
  check "the surface never came back up" 'awk "BEGIN { exit !($last <= $smin + 1e-6) }"'
  if awk "BEGIN { exit !($expected > 0.001) }"; then
    check "the force stays near F_y while deforming (mean $fmean N)" 'awk "BEGIN { exit !($fmean > 2.4 && $fmean < 3.6) }"'
  fi
fi
echo "$pass passed, $fail failed"
[ $fail = 0 ]
