#!/usr/bin/env bash
# Chain assembly of the 256-particle suspension (examples/chain_suspension.rs, 384², to t = 3 s)
# for several generator seeds, run by two binaries alternating on the same machine: wall time
# of each run, and the chain statistics at t = 3 s (examples/chain_measure.rs): the fraction of
# particles chained along the field and the mean chain length (particles per chain).
#
#   scripts/chain_statistics.sh [-s "1 2 3"] [-n RANKS] [-w DIR] BASE NEW ["NEW [time] lines"]
#
# BASE, NEW: depsim binaries. The optional third argument is added to NEW's `[time]` table
# (for instance 'max_displacement = 2'; `\n` separates lines). The runs go into a new
# directory under /tmp, which is kept; -w DIR reuses one, and skips the runs it finished.
# Needs the examples built: cargo build --release --example chain_suspension --example chain_measure
set -euo pipefail
seeds="1 2 3"; ranks=2; work=
usage="usage: $0 [-s SEEDS] [-n RANKS] [-w DIR] BASE NEW [TIME_LINES]"
while getopts "s:n:w:" o; do
  case $o in
    s) seeds=$OPTARG ;; n) ranks=$OPTARG ;; w) work=$(realpath "$OPTARG") ;;
    *) echo "$usage" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[ $# -ge 2 ] || { echo "$usage" >&2; exit 2; }
base=$(realpath "$1"); new=$(realpath "$2"); extra=${3:-}
here=$(cd "$(dirname "$0")/.." && pwd)
gen="$here/target/release/examples/chain_suspension"
measure="$here/target/release/examples/chain_measure"
[ -n "$work" ] || work=$(mktemp -d /tmp/chain_statistics.XXXXXX)
echo "work directory: $work; load average: $(cut -d' ' -f1-3 /proc/loadavg)"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
run() { # LABEL BINARY SEED TIME_LINES -> "wall steps evaluations chained mean"
  local dir="$work/$1-$3"
  if [ ! -f "$dir/wall" ]; then
    rm -rf "$dir"; mkdir -p "$dir"
    "$gen" "$dir/scene.toml" "$3" > /dev/null
    sed -i -e "s#^directory = .*#directory = \"$dir/out\"#" "$dir/scene.toml"
    if [ -n "$4" ]; then sed -i -e "s/^\[time\]$/[time]\n$4/" "$dir/scene.toml"; fi
    local t0 t1
    t0=$(date +%s.%N)
    (cd "$dir" && mpirun --oversubscribe -n "$ranks" "$2" run scene.toml > log 2>&1)
    t1=$(date +%s.%N)
    awk "BEGIN {printf \"%.1f\", $t1 - $t0}" > "$dir/wall"
  fi
  local line steps evals
  # The run's log: out/run.log, or its standard output for binaries that wrote none.
  line=$({ cat "$dir/out/run.log" 2>/dev/null || true; cat "$dir/log"; } | awk '/finished at/ && !f {print; f = 1}')
  steps=$(echo "$line" | sed -E 's/.*: ([0-9]+) steps.*/\1/')
  evals=$(echo "$line" | sed -E 's/.*, ([0-9]+) coupled evaluations.*/\1/')
  "$measure" "$dir/scene.toml" "$dir/out/trajectories.csv" > "$dir/chains.md"
  # Last row: | t | chained ∥ | chained ⊥ | longest ∥ | mean ∥ | bonds ∥ | bonds ⊥ |
  local last
  last=$(tail -n 1 "$dir/chains.md")
  echo "$(cat "$dir/wall") $steps $evals $(echo "$last" | awk -F'|' '{print $3, $6}')"
}
echo "| seed | binary | wall s | steps | evaluations | chained ∥ at 3 s | mean chain length |"
echo "|---|---|---|---|---|---|---|"
declare -a wb wn
for s in $seeds; do
  read -r w st ev c m < <(run base "$base" "$s" ""); wb+=("$w")
  echo "| $s | base | $w | $st | $ev | $c | $m |"
  read -r w st ev c m < <(run new "$new" "$s" "$extra"); wn+=("$w")
  echo "| $s | new | $w | $st | $ev | $c | $m |"
done
tb=$(printf '%s\n' "${wb[@]}" | awk '{s+=$1} END {print s}')
tn=$(printf '%s\n' "${wn[@]}" | awk '{s+=$1} END {print s}')
echo "total wall: base $tb s, new $tn s, ratio $(awk "BEGIN {printf \"%.2f\", $tb / $tn}"); load average now: $(cut -d' ' -f1-3 /proc/loadavg)"
