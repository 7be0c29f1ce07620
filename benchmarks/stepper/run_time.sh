#!/usr/bin/env bash
# The default scene (`depsim run`, case 2c at 256² to t = 5 s, fields and PNGs every 0.1 s)
# on one rank with two binaries side by side, alternating, and each run's trajectories against
# a reference run made by the same binary (so with the same Stokes coupling): case 2c at 256²
# with quarter steps (max_step 0.0125 s; Heun, the former default) and no field output.
#
#   benchmarks/stepper/run_time.sh BASE NEW [REPEATS] [BASE_REFERENCE_DIR NEW_REFERENCE_DIR]
#
# BASE, NEW: depsim binaries (BASE: today's main). *_REFERENCE_DIR: finished reference runs to
# reuse (their trajectories.csv); without them both references are run first (about 800
# coupled evaluations each, 4 minutes each on an idle core). Prints wall seconds, steps and
# evaluations of each run, the ratio of median wall times, and the largest deviations up to
# t = 2 s and to 5 s (deviation.py).
set -euo pipefail
base=$(realpath "$1"); new=$(realpath "$2"); repeats=${3:-1}
ref_base=${4:-}; ref_new=${5:-}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
reference() { # label binary extra-time-key -> directory of trajectories.csv
  local dir="$work/reference-$1"
  mkdir -p "$dir"
  # Case 2c (the default scene) with quarter steps and no fields.
  sed -e "s/^max_step = 0.05/max_step = 0.0125$3/" -e "s#out/2c#$dir/out#" \
      -e 's/^checkpoint_every = 1.0/fields = false\npng = false/' \
      "$here/../../inputs/paper/2c.toml" > "$dir/scene.toml"
  "$2" run "$dir/scene.toml" > "$dir/log" 2>&1
  echo "$dir/out"
}
# BASE predates `[time] scheme` (its only scheme is Heun); NEW is told to use Heun.
[ -n "$ref_base" ] || ref_base=$(reference base "$base" "")
[ -n "$ref_new" ] || ref_new=$(reference new "$new" '\nscheme = "heun"')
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
  ref=$ref_base; [ "$who" = new ] && ref=$ref_new
  for until in 2.0 5.0; do
    echo "$who against its reference, t <= $until s:"
    python3 "$here/deviation.py" "$ref/trajectories.csv" "$work/$who/out/default/trajectories.csv" --until "$until" | tail -n 3
  done
done
