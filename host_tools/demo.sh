#!/bin/sh
# The demo behind `make run`: the sim-board image in lockstep, with the timing table.
# usage: demo.sh IMAGE HAPTICCTL [extra image args]
set -eu
img=$1; ctl=$2; shift 2
: "$ctl"
exec "$img" --lockstep --duration 10 --stats "$@"
