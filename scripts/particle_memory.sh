#!/usr/bin/env bash
# Peak resident memory per rank of one coupled evaluation (`depsim velocities`) of a scene,
# for each binary given, on each rank count: the measure of issue 15 (docs/decomposition.md).
#
#   scripts/particle_memory.sh [-s scene] [-n "1 2 4"] binary...
#
# Prints one line per (binary, ranks): the peak RSS of every rank in MB (10^6 bytes) and
# their maximum, and, for the first binary, the baseline: `depsim check` on 1 rank.
set -euo pipefail
scene=inputs/examples/chains_256.toml
ranks="1 2 4"
while getopts "s:n:" o; do
    case $o in
        s) scene=$OPTARG ;;
        n) ranks=$OPTARG ;;
        *) exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ $# -ge 1 ] || { echo "usage: $0 [-s scene] [-n ranks] binary..." >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=scripts/rank_measure.sh
. "$here/rank_measure.sh"
rank_measure_init "$tmp"
measure() { # binary ranks command → "r0 r1 ... | max" in MB
    local bin=$1 n=$2 cmd=$3 vals=() max=0 b
    rank_rss "$tmp" "$n" /dev/null "$bin" "$cmd" "$scene"
    for b in "${RANK_RSS[@]}"; do
        vals+=("$(awk -v b="$b" 'BEGIN{printf "%.1f", b/1e6}')")
        max=$(awk -v a="$max" -v b="$b" 'BEGIN{print (b>a)?b:a}')
    done
    echo "${vals[*]} | max $(awk -v b="$max" 'BEGIN{printf "%.1f", b/1e6}')"
}
echo "scene $scene"
echo "baseline (check, 1 rank, $1): $(measure "$1" 1 check)"
for bin in "$@"; do
    for n in $ranks; do
        echo "$bin ${CMD:-velocities} on $n: $(measure "$bin" "$n" "${CMD:-velocities}")"
    done
done
