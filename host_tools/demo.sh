#!/bin/sh
# The demo behind `make run`: the dissertation's virtual clay (section 5.3) through the product,
# the rig as one machine. The sim-board image runs in real time with its link on a pseudo-terminal
# while scenarios/clay_dent.toml moves the hand: it carries the PUMA 20 cm across to the clay (fixed
# in the world) by admittance, then the finger presses it (a gentle press, then a firm one above the
# yield force). hapticctl pushes scenes/clay.toml, starts it, and runs the NURBS clay on the
# telemetry, streaming its surface back at 50 Hz; then status, stop and a summary. Output in
# DEMO_OUT (default build/demo): telemetry.csv and its charts telemetry.png (hapticctl plot),
# rig.png (the arm's motion beside the finger's: eq. 5.1's terms from the image's own log,
# image_telemetry.csv), clay_dent.png (the sculpted block, the finger path and the force), the
# image's and hapticctl's output.
# usage: demo.sh IMAGE HAPTICCTL [extra image args]
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
abs() { case $1 in /*) echo "$1" ;; *) echo "$PWD/$1" ;; esac; }
img=$(abs "$1"); ctl=$(abs "$2"); shift 2
cd "$here"
out=$(abs "${DEMO_OUT:-build/demo}")
mkdir -p "$out"
rm -f "$out/telemetry.csv" "$out/telemetry.png" "$out/clay_dent.png" "$out/image_telemetry.csv" "$out/rig.png"
"$img" --allow-non-rt --duration 17 --link pty --stats --scenario scenarios/clay_dent.toml \
  --log "$out/image_telemetry.csv" "$@" \
  >"$out/image.out" 2>"$out/image.err" &
pid=$!
trap 'kill "$pid" 2>/dev/null || true' EXIT
path=""
for _ in $(seq 50); do
  path=$(sed -n 's/.*link pty \([^ ]*\).*/\1/p' "$out/image.out")
  [ -n "$path" ] && break
  sleep 0.1
done
[ -n "$path" ] || { echo "demo: the image did not open its pty"; cat "$out/image.err"; exit 1; }
link="serial:$path"
echo "== image running on the sim board (scenario clay_dent), link $link"
clay_pos=$(sed -n 's/^pos_m *= *\([-0-9.e]*\).*/\1/p' scenes/clay.toml | head -1)
echo "== hapticctl push scenes/clay.toml (a clay surface fixed in the world $clay_pos m above the finger's start height: 2000 N/m, yield 3 N)"
"$ctl" --link "$link" push scenes/clay.toml
echo "== hapticctl nmt start"
"$ctl" --link "$link" nmt start
echo "== hapticctl stream clay:scenes/clay_dent.toml (12 s; the hand carries the arm to the clay, the finger presses; the NURBS clay on the telemetry, its surface streamed)"
# From DEMO_OUT: the clay file's png is relative to where hapticctl runs.
if ! (cd "$out" && "$ctl" --link "$link" stream "clay:$here/scenes/clay_dent.toml" --rate 100 --duration 12 \
  --csv telemetry.csv >stream.out 2>&1); then
  cat "$out/stream.out"; echo "demo: hapticctl stream failed"; exit 1
fi
cat "$out/stream.out"
echo "== hapticctl status"
"$ctl" --link "$link" status
echo "== hapticctl nmt stop"
"$ctl" --link "$link" nmt stop
kill -INT "$pid"
wait "$pid" || true
trap - EXIT
echo "== hapticctl plot telemetry.csv"
"$ctl" plot "$out/telemetry.csv" --png "$out/telemetry.png" --title "clay dent: telemetry over the link"
echo "== hapticctl plot image_telemetry.csv (the arm's motion beside the finger's)"
"$ctl" plot "$out/image_telemetry.csv" --png "$out/rig.png" --panel y_puma_m,y_exo_m,e_psd_m \
  --panel finger_pos_m,surface_pos_m --panel force_act_n --title "the rig as one: eq. 5.1 terms (the arm, the linkage, the PSD) and the finger"
echo "== summary"
# The arm's motion (eq. 5.1's y_puma) and the finger's flexion on it (y_exo), from the image's log.
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  NR == 2 { y0 = $c["puma_q1_rad"] }
  { p = $c["y_puma_m"]; x = $c["y_exo_m"]; q = $c["puma_q1_rad"] - y0; q = q < 0 ? -q : q; if (q > qm) qm = q;
    a = p < 0 ? -p : p; if (a > pm) pm = a; if (x > xm) xm = x; if (x < xn) xn = x }
  END { printf "arm: the hand swung it %.3f rad about joint 1 across to the clay, %.1f mm at most along the rendered axis (y_puma); the finger flexed %.1f..%.1f mm on it (y_exo)\n",
               qm, 1e3 * pm, 1e3 * xn, 1e3 * xm }' "$out/image_telemetry.csv"
# Columns by name; the clay is above the finger (scenes/clay.toml: side = "above"), so depths into
# it are (finger or surface) - the clay's position.
awk -F, -v s0="$clay_pos" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { n++; f = $c["finger_pos_m"] - s0; s = $c["surface_pos_m"] - s0; F = $c["force_act_n"]; F = F < 0 ? -F : F;
    if (f > fd) fd = f; if (F > fm) fm = F; if (n > 1 && s > prev + 1e-6) { nm++; fs += F } prev = s; last = s;
    if ($0 ~ /SAFE_STOP/ && !stop) stop = $c["t_s"] }
  END { printf "telemetry: %d samples; finger at most %.2f mm into the clay, peak force %.2f N\n", n, 1e3 * fd, fm;
        printf "dent: %.2f mm (finger depth - F_y / K = %.2f mm); force while the clay flowed: %.2f N (yield 3 N)\n",
               1e3 * last, 1e3 * (fd - 0.0015), nm ? fs / nm : 0;
        if (stop) printf "the image left ACTIVE at %.2f s\n", stop }' "$out/telemetry.csv"
grep "exohaptics: board" "$out/image.out" || true
grep -E "^(link|wake_latency) " "$out/image.out" || true
echo "(pictures $out/clay_dent.png, $out/telemetry.png and $out/rig.png; telemetry $out/telemetry.csv and $out/image_telemetry.csv; image log $out/image.out)"
