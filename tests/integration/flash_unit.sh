#!/bin/bash
# `make flash BOARD=isu_haptic DESTDIR=dir` installs the image and a systemd unit set up for real time.
set -u
cd "$EXO_ROOT"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
. "${EXO_ROOT:-$(dirname "$0")/../..}/tests/support/check.sh"

make --no-print-directory BOARD=isu_haptic SANITIZE="${EXO_SANITIZE:-0}" flash DESTDIR="$tmp/root" >"$tmp/log" 2>&1; rc=$?
cat "$tmp/log"
unit="$tmp/root/etc/systemd/system/exohaptics.service"
check "flash succeeds" '[ $rc = 0 ]'
check "image installed and executable" '[ -x "$tmp/root/opt/exohaptics/bin/exohaptics" ]'
check "installed image is the built one" 'cmp -s "$tmp/root/opt/exohaptics/bin/exohaptics" "$EXO_ISU_BUILD/exohaptics"'
check "unit installed" '[ -f "$unit" ]'
val() { sed -n "s/^$1=//p" "$unit"; }
check "FIFO scheduling" '[ "$(val CPUSchedulingPolicy)" = fifo ]'
check "RT priority 80 in the unit and on the command line" '[ "$(val CPUSchedulingPriority)" = 80 ] && val ExecStart | grep -q -- "--rt-priority 80"'
check "CPU affinity" '[ -n "$(val CPUAffinity)" ] && val ExecStart | grep -q -- "--cpu $(val CPUAffinity)"'
check "memlock unlimited" '[ "$(val LimitMEMLOCK)" = infinity ]'
check "rtprio limit" '[ "$(val LimitRTPRIO)" -ge 80 ]'
check "restart policy" '[ "$(val Restart)" = on-failure ] && [ -n "$(val RestartSec)" ] && [ -n "$(val StartLimitBurst)" ]'
check "no restart after a missing card (exit 5) or another exit a restart cannot cure" '[ "$(val RestartPreventExitStatus)" = "2 3 4 5" ]'
check "capabilities for port I/O and RT" 'val AmbientCapabilities | grep -q CAP_SYS_RAWIO && val AmbientCapabilities | grep -q CAP_SYS_NICE'
check "image path matches ExecStart" 'val ExecStart | grep -q "^/opt/exohaptics/bin/exohaptics "'
if command -v systemd-analyze >/dev/null 2>&1; then
  # Every complaint counts, but the image's path: it is installed under DESTDIR, not at /opt.
  bad=$(systemd-analyze verify "$unit" 2>&1 | grep -v "/opt/exohaptics/bin/exohaptics is not executable" | grep -v '^$')
  check "systemd-analyze verify: no unknown key or other complaint ($bad)" '[ -z "$bad" ]'
else
  echo "skip: systemd-analyze not available (systemd-analyze verify not run)"
fi
check "limits.d file for manual runs" 'grep -q rtprio "$tmp/root/etc/security/limits.d/99-exohaptics.conf"'

finish
