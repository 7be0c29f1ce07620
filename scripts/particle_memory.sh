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
# /usr/bin/time cannot name a file per rank: wrap it.
cat > "$tmp/wrap.sh" <<'W'
#!/usr/bin/env bash
exec /usr/bin/time -f "%M" -o "$RSS_DIR/rss.$OMPI_COMM_WORLD_RANK" "$@"
W
chmod +x "$tmp/wrap.sh"
measure() { # binary ranks command → "r0 r1 ... | max" in MB
    local bin=$1 n=$2 cmd=$3
    rm -f "$tmp"/rss.*
    RSS_DIR=$tmp mpirun --oversubscribe -x RSS_DIR -np "$n" "$tmp/wrap.sh" "$bin" "$cmd" "$scene" \
        >/dev/null 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
    local vals=() max=0
    for r in $(seq 0 $((n - 1))); do
        local kb
        kb=$(tail -n 1 "$tmp/rss.$r")
        vals+=("$(awk -v k="$kb" 'BEGIN{printf "%.1f", k*1024/1e6}')")
        max=$(awk -v a="$max" -v b="$kb" 'BEGIN{print (b>a)?b:a}')
    done
    echo "${vals[*]} | max $(awk -v k="$max" 'BEGIN{printf "%.1f", k*1024/1e6}')"
}
echo "scene $scene"
echo "baseline (check, 1 rank, $1): $(measure "$1" 1 check)"
for bin in "$@"; do
    for n in $ranks; do
        echo "$bin ${CMD:-velocities} on $n: $(measure "$bin" "$n" "${CMD:-velocities}")"
    done
done
