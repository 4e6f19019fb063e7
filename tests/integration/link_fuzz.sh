#!/bin/bash
# A short libFuzzer run (1 s per target: make test's time budget; `make fuzz` runs 10 s and
# `make fuzz-long` 10^7 inputs) of the SLCAN parser, the frame/scene decoders, the SDO
# segment handling, the TOML scene parser and the link task's receive path, seeded with valid
# scene blobs and SLCAN sessions (tests/fuzz/seeds), as part of `make test`.
set -eu
cd "$EXO_ROOT"
if ! command -v clang++ >/dev/null; then echo "SKIP: clang++ not installed (make deps)"; exit 0; fi
make --no-print-directory fuzz FUZZ_SECONDS="${FUZZ_SECONDS:-1}"
