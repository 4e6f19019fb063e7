#!/bin/bash
# hapticctl stability: limits for every example scene and for given parameters, text and JSON.
set -euo pipefail
cd "$EXO_ROOT"
H="$EXO_HOST_BUILD/hapticctl"
PY="${EXO_PYTHON:-/usr/bin/python3}"
fail() { echo "FAIL: $*"; exit 1; }

for s in wall button yoyo mass clay clay_wall; do
  out=$("$H" stability "scenes/$s.toml") || fail "scenes/$s.toml not admitted: $out"
  echo "$out" | grep -q "admitted" || fail "$s: no verdict"
  "$H" stability "scenes/$s.toml" --json | "$PY" -c 'import json,sys; d=json.load(sys.stdin); assert d["admitted"], d; assert d["primitives"], d'
done

# Every coil primitive prints its limits beside the closed forms.
out=$("$H" stability scenes/wall.toml)
echo "$out" | grep -E "^floor +wall +2333.0" >/dev/null || fail "wall row: $out"

# The heavy-finger limit without filter or delay: 2 (Bh + B) / T = 2 (2 + 1) / 1e-3 = 6000 N/m.
"$H" stability --k 1000 --b 1 --mh 1000 --bh 2 --filter-hz 0 --delay 0 --json | "$PY" -c '
import json,sys
d=json.load(sys.stdin)
assert abs(d["k_max_npm"]-6000)/6000 < 2e-3, d
assert abs(d["colgate_brown_npm"]-2000) < 1e-6, d
assert d["stable"] is True, d'

# Over the limit: exit code 1, the verdict printed (Fig. 4-15(g): 40 N/cm is unstable).
set +e
out=$("$H" stability --k 4000 --b 10); rc=$?
set -e
[ $rc -eq 1 ] || fail "unstable wall exit code $rc"
echo "$out" | grep -q UNSTABLE || fail "no UNSTABLE: $out"

# A refused scene names primitive, field, value and limit.
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
printf 'name = "hard"\n[[primitive]]\nname = "slab"\nkind = "wall"\npos_m = 0.0\nk_npm = 5000\nb_nspm = 2\n' > "$tmp/hard.toml"
set +e
out=$("$H" stability "$tmp/hard.toml"); rc=$?
set -e
[ $rc -eq 1 ] || fail "hard wall exit code $rc"
echo "$out" | grep -q "refused: slab.k_npm = 5000, limit" || fail "refusal text: $out"
js=$("$H" stability "$tmp/hard.toml" --json) || true
echo "$js" | "$PY" -c '
import json,sys
d=json.load(sys.stdin)
assert d["admitted"] is False and d["refusal"]["field"]=="k_npm" and d["refusal"]["value"]==5000, d'

# A bad file: file, line and field.
printf 'name = "bad"\n[[primitive]]\nname = "w"\nkind = "wall"\npos_m = 0.0\nk_npn = 5\n' > "$tmp/bad.toml"
set +e
err=$("$H" stability "$tmp/bad.toml" 2>&1); rc=$?
set -e
[ $rc -eq 1 ] || fail "bad file exit code $rc"
echo "$err" | grep -q "bad.toml:6:1: w.k_npn: unknown field" || fail "parse error text: $err"

# Usage errors.
set +e
"$H" stability >/dev/null 2>&1; [ $? -eq 2 ] || fail "no args should be a usage error"
"$H" stability --k 1 --mh -1 >/dev/null 2>&1; [ $? -eq 2 ] || fail "negative mass should be a usage error"
set -e
echo "hapticctl stability: ok"
