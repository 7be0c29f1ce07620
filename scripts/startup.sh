#!/usr/bin/env bash
# Start-up time of depsim on one rank (an MPI singleton), binaries side by side: the median
# wall time of `depsim check SCENE` over REPEAT alternating runs of each binary.
#
#   scripts/startup.sh [-r REPEAT] [-s SCENE] BINARY...      (defaults 11, inputs/paper/2c.toml)
set -euo pipefail
repeat=11 scene=inputs/paper/2c.toml
while getopts "r:s:" o; do
    case $o in
        r) repeat=$OPTARG ;;
        s) scene=$OPTARG ;;
        *) exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ $# -ge 1 ] || { echo "usage: $0 [-r REPEAT] [-s SCENE] BINARY..." >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "$0: needs GNU time" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for ((i = 0; i < repeat; i++)); do
    for b in "$@"; do
        /usr/bin/time -f "%e" -a -o "$tmp/$(echo "$b" | md5sum | cut -c1-8)" "$b" check "$scene" > /dev/null
    done
done
echo "| binary | median s of \`check\` ($repeat runs) |"
echo "|---|---|"
for b in "$@"; do
    median=$(sort -g "$tmp/$(echo "$b" | md5sum | cut -c1-8)" | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}')
    echo "| $b | $median |"
done
