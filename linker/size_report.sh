#!/bin/sh
# Size report of an image: text / data / bss / .exo_state against the board's static-RAM budget.
# usage: size_report.sh IMAGE BUDGET_BYTES
set -eu
img=$1; budget=$2
size -A "$img" | awk -v budget="$budget" -v img="$img" '
  $1==".text"||$1==".rodata"||$1==".exo_tasks"||$1==".eh_frame"||$1==".init"||$1==".fini"||$1==".rela.plt"||$1==".plt"||$1==".gcc_except_table" {text+=$2}
  $1==".data"||$1==".tdata"||$1==".data.rel.ro"||$1==".init_array"||$1==".fini_array"||$1==".got"||$1==".got.plt" {data+=$2}
  $1==".bss"||$1==".tbss" {bss+=$2}
  $1==".exo_state" {state+=$2}
  $1==".exo_tasks" {tasks+=$2}
  END {
    ram = data + bss + state
    printf "size report: %s\n", img
    printf "  text   %10d bytes (code and constants; task table %d bytes)\n", text, tasks
    printf "  data   %10d bytes\n", data
    printf "  bss    %10d bytes\n", bss
    printf "  state  %10d bytes (.exo_state: static control state)\n", state
    printf "  static RAM %d of %d bytes budget (%.1f %%)\n", ram, budget, 100.0*ram/budget
  }'
