#!/bin/bash
# A short libFuzzer run (3 s per target) of the SLCAN parser, the frame/scene decoders and the
# SDO segment handling, as part of `make test`.
set -eu
cd "$EXO_ROOT"
if ! command -v clang++ >/dev/null; then echo "SKIP: clang++ not installed (make deps)"; exit 0; fi
make --no-print-directory fuzz FUZZ_SECONDS="${FUZZ_SECONDS:-3}"
