#!/bin/bash
# can-utils (Debian can-utils), as users run them: the image on a virtual CAN bus (vcan0,
# SocketCAN), candump sees its boot-up and heartbeats with DLC 1 and the node obeys cansend's
# NMT start. can-utils need SocketCAN in the kernel and a vcan0 interface (ip link add vcan0 type
# vcan; ip link set vcan0 up); so does slcanpty, which would bridge the image's SLCAN pty onto
# such a bus. Where the machine has neither, the test says so and skips (the SLCAN side is
# covered by link_python_can.py with python-can's slcan interface).
set -u
cd "$EXO_ROOT"
. tests/support/check.sh
if ! command -v candump >/dev/null || ! command -v cansend >/dev/null; then
  echo "SKIP: can-utils is not installed (apt-get install can-utils)"; exit 0
fi
if ! "${EXO_PYTHON:-/usr/bin/python3}" -c 'import socket; socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)' 2>/dev/null; then
  echo "SKIP: this kernel has no SocketCAN (socket(AF_CAN) fails: EAFNOSUPPORT); candump/slcanpty need it"; exit 0
fi
if ! ip link show vcan0 >/dev/null 2>&1; then
  echo "SKIP: no vcan0 interface (ip link add vcan0 type vcan && ip link set vcan0 up)"; exit 0
fi
tmp=$(mktemp -d); trap 'kill $img $dump 2>/dev/null; rm -rf "$tmp"' EXIT
candump -L -n 12 vcan0 > "$tmp/dump" & dump=$!
"$EXO_BUILD/exohaptics" --allow-non-rt --duration 4 --link can:vcan0,node=3 > "$tmp/img" 2>&1 & img=$!
sleep 1
cansend vcan0 000#0103
sleep 1
wait $dump
check "candump: the boot-up is 1 byte 0x00" 'grep -q "vcan0 703#00$" "$tmp/dump"'
check "candump: every heartbeat is 1 byte" '! grep "vcan0 703#" "$tmp/dump" | grep -qv "703#..$"'
check "candump: operational after cansend NMT start" 'grep -q "vcan0 703#05$" "$tmp/dump"'
wait $img
finish
