#!/usr/bin/env bash
# The default scene (`depsim run`, case 2c at 256² to t = 5 s, fields and PNGs every 0.1 s)
# on one rank with each binary given, alternating, REPEATS times: the run's wall time and its
# phases (electric, hydro, output) from the run log's total line, and the medians per binary.
# (benchmarks/stepper/run_time.sh adds the trajectories' deviation from reference runs.)
#
#   scripts/run_phases.sh [-r REPEATS] BINARY...      (default 3)
set -euo pipefail
repeat=3
while getopts "r:" o; do
    case $o in
        r) repeat=$OPTARG ;;
        *) exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ $# -ge 1 ] || { echo "usage: $0 [-r REPEATS] BINARY..." >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for ((i = 0; i < repeat; i++)); do
    for b in "$@"; do
        key=$(echo "$b" | md5sum | cut -c1-8)
        rm -rf "$tmp/run" && mkdir "$tmp/run"
        (cd "$tmp/run" && "$b" run > log 2>&1)
        grep 'run total' "$tmp/run/out/default/run.log" |
            sed -E 's/.*evaluations: ([0-9.]+) s wall: electric ([0-9.]+) s.*hydro ([0-9.]+) s.*output ([0-9.]+) s.*/\1 \2 \3 \4/' \
            >> "$tmp/$key"
    done
done
echo "| binary | runs | wall s | electric s | hydro s | output s (medians) |"
echo "|---|---|---|---|---|---|"
for b in "$@"; do
    key=$(echo "$b" | md5sum | cut -c1-8)
    python3 - "$b" "$tmp/$key" <<'PY'
import statistics, sys
rows = [list(map(float, l.split())) for l in open(sys.argv[2])]
m = [statistics.median(r[k] for r in rows) for k in range(4)]
print(f"| {sys.argv[1]} | {len(rows)} | {m[0]:.1f} | {m[1]:.1f} | {m[2]:.1f} | {m[3]:.1f} |")
PY
done
