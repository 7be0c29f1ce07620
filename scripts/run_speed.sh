#!/usr/bin/env bash
# Time to solution of case 2c (inputs/paper/2c.toml: 256², to t = 5 s, max_step 0.05 s) on one
# rank, two binaries side by side, no field, PNG or checkpoint output (trajectory rows every
# 0.1 s), each run's trajectories against one reference: BASE (today's main) with quarter steps
# (Heun, max_step 0.0125 s, as benchmarks/stepper/run_time.sh).
#
#   scripts/run_speed.sh BASE NEW [REFERENCE_DIR]
#
# Runs, in this order: BASE; BASE with NEW's default solver tolerances written out
# (electric 1e-5, fluid 1e-6; its trajectories equal NEW's when NEW differs from BASE only in
# those defaults); NEW with its defaults. REFERENCE_DIR: a finished reference run
# to reuse (its trajectories.csv); without it the reference runs first (about 800 coupled
# evaluations, 3–4 minutes on a free core) and is kept in the work directory, which the
# script prints. Prints for each run: wall and CPU seconds (GNU time; on a shared machine
# the CPU seconds carry the comparison), steps, evaluations, interface, constraint
# and Stokes iterations per evaluation (the run log's total line), the wall-time ratio to
# BASE, and the deviation from the reference at t = 0.5, 1, 2 s and the end (deviation.py
# --at) and the largest up to 2 s.
set -euo pipefail
base=$(realpath "$1"); new=$(realpath "$2"); ref=${3:-}
here=$(cd "$(dirname "$0")" && pwd)
scene="$here/../inputs/paper/2c.toml"
deviation="$here/../benchmarks/stepper/deviation.py"
work=$(mktemp -d /tmp/run_speed.XXXXXX)
echo "work directory: $work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# scene DIR MAX_STEP_LINE EXTRA_SECTIONS: case 2c writing trajectories only, into DIR/out,
# its `max_step = 0.05` line replaced by MAX_STEP_LINE (printf %b escapes).
scene() {
  mkdir -p "$1"
  sed -e "s#^directory = .*#directory = \"$1/out\"#" \
      -e 's/^checkpoint_every = .*/fields = false\npng = false/' \
      -e "s/^max_step = 0.05$/$2/" "$scene" > "$1/scene.toml"
  printf '%b' "$3" >> "$1/scene.toml"
}

# run LABEL BINARY MAX_STEP_LINE EXTRA_SECTIONS -> "wall cpu steps evaluations iterations"
run() {
  local dir="$work/$1"
  scene "$dir" "$3" "$4"
  /usr/bin/time -f "%e %U %S" -o "$dir/time" nice -n 5 "$2" run --verbose "$dir/scene.toml" > "$dir/log" 2>&1
  local fin total wall cpu
  read -r wall user sys < "$dir/time"
  cpu=$(awk "BEGIN {printf \"%.2f\", $user + $sys}")
  fin=$(grep "^finished at" "$dir/log")
  total=$(grep "run total" "$dir/log" | tail -n 1)
  local steps evals its
  steps=$(echo "$fin" | sed -E 's/.*: ([0-9]+) steps.*/\1/')
  evals=$(echo "$fin" | sed -E 's/.*, ([0-9]+) coupled evaluations.*/\1/')
  its=$(echo "$total" | sed -E 's/.*, ([0-9.]+) interface iterations each.*, ([0-9.]+) constraint and ([0-9.]+) Stokes iterations each.*/\1 \2 \3/')
  echo "$wall $cpu $steps $evals $its"
}

if [ -z "$ref" ]; then
  echo "reference: BASE, Heun, max_step 0.0125 s ..."
  run reference "$base" 'max_step = 0.0125\nscheme = "heun"' '' > /dev/null
  grep "^finished at" "$work/reference/log"
  ref="$work/reference/out"
fi

loose='\n[solver]\nelectric_tolerance = 1e-5\nfluid_tolerance = 1e-6\n'
labels=("base" "base, tolerances 1e-5 / 1e-6" "new, defaults")
bins=("$base" "$base" "$new")
extra=("" "$loose" "")
echo "| run | wall s | CPU s | ratio to base, wall / CPU | steps | evaluations | interface / constraint / Stokes iterations per evaluation |"
echo "|---|---|---|---|---|---|---|"
declare -a walls cpus
for i in 0 1 2; do
  read -r w c st ev ei ci si < <(run "r$i" "${bins[$i]}" 'max_step = 0.05' "${extra[$i]}")
  walls[i]=$w; cpus[i]=$c
  echo "| ${labels[$i]} | $w | $c | $(awk "BEGIN {printf \"%.2f / %.2f\", ${walls[0]} / $w, ${cpus[0]} / $c}") | $st | $ev | $ei / $ci / $si |"
done
if cmp -s "$work/r1/out/trajectories.csv" "$work/r2/out/trajectories.csv"; then
  echo "trajectories of '${labels[1]}' and '${labels[2]}': identical"
else
  echo "trajectories of '${labels[1]}' and '${labels[2]}': differ"
fi
end=$(grep '^end' "$scene" | sed -E 's/end = ([0-9.]+)/\1/')
for i in 0 1 2; do
  echo "${labels[$i]} against the reference:"
  python3 "$deviation" "$ref/trajectories.csv" "$work/r$i/out/trajectories.csv" --at "0.5,1,2,$end"
  python3 "$deviation" "$ref/trajectories.csv" "$work/r$i/out/trajectories.csv" --until 2 | tail -n 3
done
