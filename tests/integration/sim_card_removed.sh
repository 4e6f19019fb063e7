#!/bin/bash
# A missing card ends init: the sim image with each of the five cards taken out of its slot in
# turn (--remove-card; the emulated slot then reads all ones, like an empty ISA slot) must name
# that card and its I/O region, say that no card answers, and exit with the init-failure code 5
# (docs/architecture.md) before the executive runs. The scenario field `removed_cards` does the
# same, and with every card in place the same short run exits 0. Lockstep, 0.05 s: about 1 s.
set -u
img="$EXO_BUILD/exohaptics"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
. "${EXO_ROOT:-$(dirname "$0")/../..}/tests/support/check.sh"
cd "${EXO_ROOT:-$(dirname "$0")/../..}"
[ "${EXO_BOARD:-sim}" = sim ] || { echo "skip: the sim board only"; exit 0; }

# The card names of the sim and the names, regions the image prints (firmware/rig/rig.hpp).
declare -A title=([at_mio16]="NI AT-MIO-16 at 0x220-0x23f" [at_ao10]="NI AT-AO-10 at 0x1c0-0x1df"
                  [tech80_5312b]="Tech-80 5312B at 0x300-0x303" [trc004]="Trident TRC006/TRC004 at 0x280-0x2bf"
                  [adac5532_ft]="ADAC 5532 (ATI F/T) at 0x2c0-0x2cf")

"$img" --lockstep --duration 0.05 >"$tmp/all.out" 2>"$tmp/all.err"
rc=$?
check "every card in place: exit 0 (got $rc)" '[ "$rc" = 0 ] && grep -q "exohaptics: board sim" "$tmp/all.out"'
check "every card in place: no card reported" '! grep -q "no card answers" "$tmp/all.err"'

for card in at_mio16 at_ao10 tech80_5312b trc004 adac5532_ft; do
  "$img" --lockstep --duration 0.05 --remove-card "$card" >"$tmp/$card.out" 2>"$tmp/$card.err"
  rc=$?
  sed -n 1,3p "$tmp/$card.err"
  check "$card removed: exit code 5 (got $rc)" '[ "$rc" = 5 ]'
  check "$card removed: the card and its region named" 'grep -qF "rig: ${title[$card]}: no card answers" "$tmp/$card.err"'
  check "$card removed: exactly one card reported" '[ "$(grep -c "no card answers" "$tmp/$card.err")" = 1 ]'
  check "$card removed: the image says init failed" 'grep -q "initialisation failed.*exit code 5" "$tmp/$card.err"'
  check "$card removed: the executive never ran" '! grep -q "exohaptics: board sim, virtual" "$tmp/$card.out"'
done

# Through a scenario file: two cards out, both named, the first failure's code.
cat >"$tmp/two_out.toml" <<'EOF'
[scenario]
name = "two cards removed"
duration_s = 0.05
removed_cards = ["trc004", "adac5532_ft"]
EOF
"$img" --lockstep --scenario "$tmp/two_out.toml" >"$tmp/two.out" 2>"$tmp/two.err"
rc=$?
check "scenario removed_cards: exit code 5 (got $rc)" '[ "$rc" = 5 ]'
check "scenario removed_cards: both cards named" \
  'grep -qF "${title[trc004]}: no card answers" "$tmp/two.err" && grep -qF "${title[adac5532_ft]}: no card answers" "$tmp/two.err"'

# A name the sim does not know is refused where it stands (file:line:field), as a bad scenario.
printf '[scenario]\nremoved_cards = ["at_mio61"]\n' >"$tmp/bad.toml"
"$img" --lockstep --scenario "$tmp/bad.toml" >"$tmp/bad.out" 2>"$tmp/bad.err"
rc=$?
check "unknown card in a scenario: exit 3 (got $rc)" '[ "$rc" = 3 ]'
check "unknown card in a scenario: file:line:field" 'grep -q "bad.toml:2:.*scenario.removed_cards\[0\]: unknown card" "$tmp/bad.err"'
"$img" --lockstep --remove-card nothing >"$tmp/bad2.out" 2>"$tmp/bad2.err"
rc=$?
check "unknown --remove-card: usage error 2 (got $rc)" '[ "$rc" = 2 ]'
finish
