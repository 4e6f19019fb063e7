#!/bin/bash
# The committed generated PUMA dynamics header must equal the generator's output (about 7 s).
set -euo pipefail
cd "${EXO_ROOT:-$(dirname "$0")/../..}"
"${EXO_PYTHON:-/usr/bin/python3}" host_tools/dyngen/check_fresh.py
