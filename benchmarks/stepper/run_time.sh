#!/usr/bin/env bash
# The default scene (`depsim run`, case 2c at 256² to t = 5 s, fields and PNGs every 0.1 s)
# on one rank with two binaries side by side, alternating, and each run's trajectories against
# a reference run: BASE at 256² with quarter steps (max_step 0.0125 s) and no field output.
#
#   benchmarks/stepper/run_time.sh BASE NEW [REPEATS] [REFERENCE_DIR]
#
# BASE, NEW: depsim binaries (BASE: today's main). REFERENCE_DIR: a finished reference run to
# reuse (its trajectories.csv); without it the reference is run first (about 800 coupled
# evaluations, 4 minutes on an idle core). Prints wall seconds, steps and evaluations of each
# run, the ratio of median wall times, and the largest deviations up to t = 2 s and to 5 s
# (deviation.py).
set -euo pipefail
base=$(realpath "$1"); new=$(realpath "$2"); repeats=${3:-1}; ref=${4:-}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
if [ -z "$ref" ]; then
  ref="$work/reference"
  mkdir -p "$ref"
  # Case 2c (the default scene) with quarter steps and no fields.
  sed -e 's/^max_step = 0.05/max_step = 0.0125/' -e "s#out/2c#$ref/out#" \
      -e 's/^checkpoint_every = 1.0/fields = false\npng = false/' \
      "$here/../../inputs/paper/2c.toml" > "$ref/scene.toml"
  "$base" run "$ref/scene.toml" > "$ref/log" 2>&1
  ref="$ref/out"
fi
one() { # label binary -> "seconds steps evaluations"
  local dir="$work/$1"
  rm -rf "$dir"; mkdir -p "$dir"
  local t0 t1
  t0=$(date +%s.%N)
  (cd "$dir" && "$2" run > log 2>&1)
  t1=$(date +%s.%N)
  local line
  line=$(grep "^finished at" "$dir/log")
  local steps evals
  steps=$(echo "$line" | sed -E 's/.*: ([0-9]+) steps.*/\1/')
  evals=$(echo "$line" | sed -E 's/.*, ([0-9]+) coupled evaluations.*/\1/')
  echo "$(awk "BEGIN {print $t1 - $t0}") $steps $evals"
}
declare -a tb tn
for r in $(seq "$repeats"); do
  read -r s st ev < <(one base "$base"); tb+=("$s"); echo "base run $r: $s s, $st steps, $ev evaluations"
  read -r s st ev < <(one new "$new"); tn+=("$s"); echo "new  run $r: $s s, $st steps, $ev evaluations"
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
mb=$(median "${tb[@]}"); mn=$(median "${tn[@]}")
echo "median wall: base $mb s, new $mn s, ratio $(awk "BEGIN {printf \"%.2f\", $mb / $mn}")"
for who in base new; do
  for until in 2.0 5.0; do
    echo "$who against the reference, t <= $until s:"
    python3 "$here/deviation.py" "$ref/trajectories.csv" "$work/$who/out/default/trajectories.csv" --until "$until" | tail -n 3
  done
done
