#!/usr/bin/env bash
# The default scene (inputs/default.toml, case 2c at 256² to t = 5 s) with several displacement
# bounds `[time] max_displacement` and error tolerances `[time] tolerance`, against one
# reference run of the same binary (Heun, max_step 0.0125 s, no pictures): wall and CPU
# seconds, evaluations, and the largest deviation up to t = 2 s
# (benchmarks/stepper/deviation.py). Two output modes: `land`, the scene as it is (fields and
# PNGs every 0.1 s, so the steps land on the output times), and `free`, trajectory rows only
# (the steps are free; rows come from the steps' interpolant).
#
#   scripts/displacement_bound.sh [-t "TOLERANCES"] [-m "land free"] [-r REFERENCE_DIR] BINARY ["0.5 1 2 4"]
#
# TOLERANCES in cells (default: the scene's default, 5e-2 cells); REFERENCE_DIR a finished
# reference run of this script (its work directory's `reference`) to reuse.
set -euo pipefail
tols=default; modes=land; reference=
while getopts "t:m:r:" o; do
  case $o in
    t) tols=$OPTARG ;; m) modes=$OPTARG ;; r) reference=$(realpath "$OPTARG") ;;
    *) echo "usage: $0 [-t TOLERANCES] [-m MODES] [-r REFERENCE_DIR] BINARY [BOUNDS]" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
bin=$(realpath "$1"); bounds=${2:-"0.5 1 2 4"}
here=$(cd "$(dirname "$0")" && pwd)
scene="$here/../inputs/default.toml"
deviation="$here/../benchmarks/stepper/deviation.py"
work=$(mktemp -d /tmp/displacement_bound.XXXXXX)
echo "work directory: $work"
# Cell size of the default scene (150 µm over 256 cells), for tolerances given in cells.
h=$(awk 'BEGIN {print 150 / 256}')
# make DIR TIME_LINES MODE: the default scene writing into DIR/out.
make() {
  mkdir -p "$1"
  sed -e "s#^directory = .*#directory = \"$1/out\"#" -e "s/^end = 5.0$/end = 5.0\n$2/" "$scene" > "$1/scene.toml"
  case $3 in
    free) sed -i 's/^every = 0.1$/every = 0.1\nfields = false\npng = false/' "$1/scene.toml" ;;
    land) ;;
    *) echo "unknown mode $3 (land or free)" >&2; exit 2 ;;
  esac
}
run() { # DIR -> "wall cpu evaluations"
  /usr/bin/time -f "%e %U %S" -o "$1/time" nice -n 5 "$bin" run "$1/scene.toml" > "$1/log" 2>&1
  read -r wall user sys < "$1/time"
  local ev
  ev=$(grep "^finished at" "$1/out/run.log" | sed -E 's/.*, ([0-9]+) coupled evaluations.*/\1/')
  echo "$wall $(awk "BEGIN {printf \"%.2f\", $user + $sys}") $ev"
}
if [ -z "$reference" ]; then
  reference="$work/reference"
  make "$reference" 'max_step = 0.0125\nscheme = "heun"' free
  read -r w c e < <(run "$reference")
  echo "reference: $e evaluations, $w s"
fi
echo "| outputs | tolerance (cells) | max_displacement (cells) | wall s | CPU s | evaluations | largest deviation from the reference up to t = 2 s |"
echo "|---|---|---|---|---|---|---|"
for m in $modes; do
  for t in $tols; do
    line=
    [ "$t" = default ] || line="\ntolerance = $(awk "BEGIN {print $t * $h}")"
    for d in $bounds; do
      dir="$work/$m-t$t-d$d"
      make "$dir" "max_displacement = $d$line" "$m"
      read -r w c e < <(run "$dir")
      dev=$(python3 "$deviation" "$reference/out/trajectories.csv" "$dir/out/trajectories.csv" --until 2 | tail -n 3 | sed -E 's/^ *largest //' | paste -sd ';' -)
      echo "| $m | $t | $d | $w | $c | $e | $dev |"
    done
  done
done
