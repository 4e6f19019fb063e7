#!/bin/bash
# docs/frames.png must equal what host_tools/frames/draw_frames.py draws from the sources now
# (the mounting transform, the DH rows, the payload): `make frames` regenerates it.
set -euo pipefail
cd "${EXO_ROOT:-$(dirname "$0")/../..}"
"${EXO_PYTHON:-/usr/bin/python3}" host_tools/frames/draw_frames.py --check docs/frames.png
