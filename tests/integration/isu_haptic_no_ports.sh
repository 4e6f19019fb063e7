#!/bin/bash
# The isu_haptic image on a machine without port access: it must say why in plain words and
# exit with the board-open code (3) without touching a port. Run unprivileged (if we are root,
# through setpriv), so that even a root shell on a real x86 PC cannot reach the hardware here.
set -u
cd "$EXO_ROOT"
make -s -j2 BOARD=isu_haptic image >/dev/null || { echo "FAIL: cannot build the isu_haptic image"; exit 1; }
img="build/isu_haptic/exohaptics"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
run=("$img" --duration 0.1)
if [ "$(id -u)" = 0 ]; then run=(setpriv --reuid=65534 --regid=65534 --clear-groups "${run[@]}"); fi
"${run[@]}" >"$tmp/out" 2>"$tmp/err"; rc=$?
cat "$tmp/err"
fail=0
[ "$rc" = 3 ] || { echo "FAIL: exit code $rc, expected 3 (board could not be opened)"; fail=1; }
grep -Eq 'port I/O: cannot claim ports 0x[0-9a-f]+-0x[0-9a-f]+ for .*\((EPERM|ENOSYS)\)' "$tmp/err" || { echo "FAIL: no plain EPERM/ENOSYS message"; fail=1; }
grep -Eq 'permission denied|no port I/O' "$tmp/err" || { echo "FAIL: the reason is not spelled out"; fail=1; }
grep -q 'outputs untouched' "$tmp/err" || { echo "FAIL: no closing line"; fail=1; }
[ "$fail" = 0 ] && echo "PASS: isu_haptic image without port access exits 3 with a plain message"
exit $fail
