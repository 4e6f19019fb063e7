#!/bin/sh
# The demo behind `make run`: the sim-board image in real time with its link on a pseudo-terminal;
# hapticctl pushes the streamed wall scene, starts it, streams a moving surface at 100 Hz while logging the
# telemetry, reads the status, stops; then a short summary.
# usage: demo.sh IMAGE HAPTICCTL [extra image args]
set -eu
img=$1; ctl=$2; shift 2
here=$(cd "$(dirname "$0")/.." && pwd)
out=${DEMO_OUT:-build/demo}
mkdir -p "$out"
"$img" --allow-non-rt --duration 20 --link pty --stats "$@" >"$out/image.out" 2>"$out/image.err" &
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
echo "== image running on the sim board, link $link"
echo "== hapticctl push scenes/wall_streamed.toml (a floor under the finger that the stream moves)"
"$ctl" --link "$link" push "$here/scenes/wall_streamed.toml"
echo "== hapticctl nmt start"
"$ctl" --link "$link" nmt start
echo "== hapticctl stream sine:0.01:1:-0.09 (3 s at 100 Hz, telemetry to $out/telemetry.csv)"
"$ctl" --link "$link" stream sine:0.01:1:-0.09 --rate 100 --duration 3 --csv "$out/telemetry.csv"
echo "== hapticctl status"
"$ctl" --link "$link" status
echo "== hapticctl nmt stop"
"$ctl" --link "$link" nmt stop
kill -INT "$pid"
wait "$pid" || true
trap - EXIT
rows=$(($(wc -l <"$out/telemetry.csv") - 1))
echo "== summary"
awk -F, 'NR > 1 { n++; s = $5 + 0; if (n == 1 || s < lo) lo = s; if (n == 1 || s > hi) hi = s; f = $7 + 0; if (f > fm) fm = f }
         END { printf "telemetry: %d samples, surface %.4f..%.4f m, peak actual force %.3f N\n", n, lo, hi, fm }' "$out/telemetry.csv"
grep "exohaptics: board" "$out/image.out" || true
grep -E "^(link|wake_latency) " "$out/image.out" || true
echo "($rows telemetry rows in $out/telemetry.csv; image log in $out/image.out)"
