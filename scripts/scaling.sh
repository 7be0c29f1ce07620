#!/usr/bin/env bash
# Strong scaling and memory of depsim on this machine: prints markdown rows for
# docs/performance.md.
#
#   scripts/scaling.sh [-r "1 2 4"] [-c "512 1024"] [-e END] [-m]
#
#   -r RANKS  rank counts (default "1 2 4"; more ranks than cores run oversubscribed)
#   -c CELLS  grids for the paper's case 2c (inputs/paper/2c.toml with `cells` changed)
#   -e END    end time of the short runs, s (default 0.02: one step, three evaluations)
#   -m        memory mode instead: peak RSS (GNU time %M) of the short run per rank
#
# For each grid and rank count: `depsim velocities --json` (solver set-up and one coupled
# evaluation: `wall_time_seconds`) and a short `depsim run` without field or PNG output (its
# run log's total line: wall time, phase costs, communication share on rank 0).
# Needs target/release/depsim (cargo build --release) and GNU time for -m.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
depsim="$root/target/release/depsim"
ranks="1 2 4" cells="512 1024" end=0.02 memory=false
while getopts "r:c:e:mh" opt; do
    case "$opt" in
        r) ranks="$OPTARG" ;;
        c) cells="$OPTARG" ;;
        e) end="$OPTARG" ;;
        m) memory=true ;;
        h) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) exit 2 ;;
    esac
done
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
work=$(mktemp -d "${TMPDIR:-/tmp}/depsim-scaling.XXXXXX")
trap 'rm -rf "$work"' EXIT
cores=$(nproc)

launch() { # ranks, command...
    local p=$1
    shift
    if [ "$p" = 1 ]; then "$@"; else mpirun --oversubscribe -n "$p" "$@"; fi
}

if $memory; then
    echo "| grid | ranks | peak RSS per rank (MiB) |"
    echo "|---|---|---|"
else
    echo "| grid | ranks | velocities s | run s | electric s | hydro s | communication s (share) |"
    echo "|---|---|---|---|---|---|---|"
fi
for n in $cells; do
    scene="$work/2c_$n.toml"
    sed -e "s/^cells = .*/cells = [$n, $n]/" -e "s/^end = .*/end = $end/" \
        -e "s|^directory = .*|directory = \"$work/out_$n\"\nfields = false\npng = false|" \
        -e "/^checkpoint_every/d" "$root/inputs/paper/2c.toml" > "$scene"
    for p in $ranks; do
        mark=""
        [ "$p" -gt "$cores" ] && mark=" (oversubscribed)"
        if $memory; then
            launch "$p" /usr/bin/time -f "RSS_KB %M" "$depsim" run "$scene" > "$work/log" 2>&1
            # The ranks' outputs interleave, so a time line may follow other text on its line.
            rss=$(grep -o 'RSS_KB [0-9]*' "$work/log" | awk '{printf "%s%.0f", sep, $2/1024; sep=", "}')
            echo "| ${n}² | $p$mark | $rss |"
            continue
        fi
        vel=$(launch "$p" "$depsim" velocities "$scene" --json 2>/dev/null |
            sed -n 's/.*"wall_time_seconds": *\([0-9.e+-]*\).*/\1/p')
        start=$(date +%s.%N)
        launch "$p" "$depsim" run --verbose "$scene" > "$work/log" 2>&1
        stop=$(date +%s.%N)
        total=$(grep "run total" "$work/log")
        wall=$(echo "$start $stop" | awk '{printf "%.2f", $2 - $1}')
        el=$(echo "$total" | sed -n 's/.*electric \([0-9.]*\) s.*/\1/p')
        hy=$(echo "$total" | sed -n 's/.*hydro \([0-9.]*\) s.*/\1/p')
        cm=$(echo "$total" | sed -n 's/.*communication \([0-9.]*\) s (\([0-9]*%\).*/\1 (\2)/p')
        printf "| %s² | %s%s | %.2f | %s | %s | %s | %s |\n" "$n" "$p" "$mark" "$vel" "$wall" "$el" "$hy" "$cm"
    done
done
