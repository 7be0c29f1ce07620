#!/usr/bin/env bash
# Peak resident memory and bytes sent per rank of one coupled evaluation (`depsim velocities
# SCENE --json`), for each binary given, on P ranks, and whether the JSON outputs are the same
# bytes: the measure of the multigrid's coarse agglomeration (issue 15, docs/decomposition.md).
#
#   scripts/mg_agglomeration.sh [-n P] [-c "384 504"] binary...
#
# Scenes: inputs/examples/chains_256.toml with `cells = [N, N]` for each N of -c (the scene is
# 384²; 504 = 63·8 halves down to a 63 x 63 coarsest level, 3 969 cells, whose dense LU is
# 126 MB). Per (scene, binary): peak RSS of every rank in MB (10^6 bytes, /usr/bin/time %M),
# then in a second run the bytes each rank sent (Open MPI's PML monitoring, point-to-point and
# collective messages, records E and I), then the SHA-256 of the JSON (its wall_time_seconds
# and evaluation_bytes_sent left out) of both runs on P ranks and of a run on 1 rank.
set -euo pipefail
ranks=4
cells="384 504"
while getopts "n:c:" o; do
    case $o in
        n) ranks=$OPTARG ;;
        c) cells=$OPTARG ;;
        *) exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ $# -ge 1 ] || { echo "usage: $0 [-n P] [-c cells] binary..." >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=scripts/rank_measure.sh
. "$(cd "$(dirname "$0")" && pwd)/rank_measure.sh"
rank_measure_init "$tmp"
# The JSON without what differs between runs and rank counts by design: the wall time and the
# bytes each rank sent.
digest() {
    python3 -c "import json, sys; d = json.load(open(sys.argv[1])); d.pop('wall_time_seconds'); d.pop('evaluation_bytes_sent', None); print(json.dumps(d, sort_keys=True))" "$1" |
        sha256sum | cut -c1-16
}
mb() { awk -v b="$1" 'BEGIN{printf "%.1f", b/1e6}'; }
for n in $cells; do
    scene=$tmp/chains_$n.toml
    sed "s/^cells = \[384, 384\]/cells = [$n, $n]/" inputs/examples/chains_256.toml > "$scene"
    grep -q "^cells = \[$n, $n\]" "$scene"
    echo "scene chains_256.toml with cells = [$n, $n], $ranks ranks"
    for bin in "$@"; do
        rank_rss "$tmp" "$ranks" "$tmp/out.json" "$bin" velocities "$scene" --json
        rss=()
        for b in "${RANK_RSS[@]}"; do rss+=("$(mb "$b")"); done
        rank_sent "$tmp" "$ranks" "$tmp/out2.json" "$bin" velocities "$scene" --json
        sent=()
        for b in "${RANK_SENT[@]}"; do sent+=("$(mb "$b")"); done
        "$bin" velocities "$scene" --json > "$tmp/one.json" 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
        printf '  %s\n    peak RSS MB per rank: %s\n    sent MB per rank:     %s\n' \
            "$bin" "${rss[*]}" "${sent[*]}"
        printf '    json sha256 on %s ranks %s (second run %s), on 1 rank %s\n' "$ranks" \
            "$(digest "$tmp/out.json")" "$(digest "$tmp/out2.json")" "$(digest "$tmp/one.json")"
    done
done
