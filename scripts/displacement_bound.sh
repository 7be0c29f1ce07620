#!/usr/bin/env bash
# The default scene (inputs/default.toml, case 2c at 256² to t = 5 s, PNG snapshots every
# 0.1 s) with several displacement bounds `[time] max_displacement`, against one reference
# run of the same binary (Heun, max_step 0.0125 s, no pictures): wall and CPU seconds,
# evaluations, and the largest deviation up to t = 2 s (benchmarks/stepper/deviation.py).
#
#   scripts/displacement_bound.sh BINARY ["0.5 1 2 4"]
set -euo pipefail
bin=$(realpath "$1"); bounds=${2:-"0.5 1 2 4"}
here=$(cd "$(dirname "$0")" && pwd)
scene="$here/../inputs/default.toml"
deviation="$here/../benchmarks/stepper/deviation.py"
work=$(mktemp -d /tmp/displacement_bound.XXXXXX)
echo "work directory: $work"
# make DIR TIME_LINES [no-pictures]: the default scene writing into DIR/out.
make() {
  mkdir -p "$1"
  sed -e "s#^directory = .*#directory = \"$1/out\"#" -e "s/^end = 5.0$/end = 5.0\n$2/" "$scene" > "$1/scene.toml"
  if [ "${3:-}" = no-pictures ]; then
    sed -i 's/^every = 0.1$/every = 0.1\nfields = false\npng = false/' "$1/scene.toml"
  fi
}
run() { # DIR -> "wall cpu evaluations"
  /usr/bin/time -f "%e %U %S" -o "$1/time" nice -n 5 "$bin" run "$1/scene.toml" > "$1/log" 2>&1
  read -r wall user sys < "$1/time"
  local ev
  ev=$(grep "^finished at" "$1/out/run.log" | sed -E 's/.*, ([0-9]+) coupled evaluations.*/\1/')
  echo "$wall $(awk "BEGIN {printf \"%.2f\", $user + $sys}") $ev"
}
make "$work/reference" 'max_step = 0.0125\nscheme = "heun"' no-pictures
read -r w c e < <(run "$work/reference")
echo "reference: $e evaluations, $w s"
echo "| max_displacement (cells) | wall s | CPU s | evaluations | largest deviation from the reference up to t = 2 s |"
echo "|---|---|---|---|---|"
for d in $bounds; do
  make "$work/d$d" "max_displacement = $d"
  read -r w c e < <(run "$work/d$d")
  dev=$(python3 "$deviation" "$work/reference/out/trajectories.csv" "$work/d$d/out/trajectories.csv" --until 2 | tail -n 3 | sed -E 's/^ *largest //' | paste -sd ';' -)
  echo "| $d | $w | $c | $e | $dev |"
done
