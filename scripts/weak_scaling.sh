#!/usr/bin/env bash
# Weak scaling of one coupled evaluation (`depsim velocities SCENE --json`): the domain grows
# along x with the ranks at a constant slab of COLS x ROWS cells and PER particles per rank
# (issue 15, "Weak scaling"; docs/decomposition.md). The scenes come from the generator of
# inputs/examples/chains_256.toml (examples/chain_suspension.rs with a box of NX x NY cells),
# at its density: 128 particles per 192 x 384 cells.
#
#   scripts/weak_scaling.sh [-n "1 2 4 8 16"] [-c COLS] [-r ROWS] [-k PER] [-s SEED] BINARY
#
# Needs the generator built: cargo build --release --example chain_suspension.
#
# Per rank count P: a P*COLS x ROWS grid with P*PER particles on P ranks; measured per rank
#   - peak RSS (/usr/bin/time -f %M around each rank), MB = 10^6 bytes;
#   - bytes sent to other ranks during the whole command, as Open MPI's monitoring components
#     count them at the PML (point-to-point messages plus the messages the collectives are
#     made of; --mca pml_monitoring_enable 2), in a second run of the same command.
# Prints a markdown table and the ratios to the smallest run (1 rank for memory; the smallest
# rank count above 1 for bytes, since one rank sends nothing). More ranks than cores are
# oversubscribed: fine for memory and bytes, not for timing (none is reported).
set -euo pipefail
ranks="1 2 4 8 16"
cols=192
rows=384
per=128
seed=1
while getopts "n:c:r:k:s:" o; do
    case $o in
        n) ranks=$OPTARG ;;
        c) cols=$OPTARG ;;
        r) rows=$OPTARG ;;
        k) per=$OPTARG ;;
        s) seed=$OPTARG ;;
        *) echo "usage: $0 [-n ranks] [-c cols] [-r rows] [-k particles per rank] [-s seed] binary" >&2; exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ $# -eq 1 ] || { echo "usage: $0 [-n ranks] [-c cols] [-r rows] [-k particles per rank] [-s seed] binary" >&2; exit 2; }
bin=$(realpath "$1")
here=$(cd "$(dirname "$0")" && pwd)
repo=$(dirname "$here")
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

gen="$repo/target/release/examples/chain_suspension"
[ -x "$gen" ] || { echo "$0: build the generator: cargo build --release --example chain_suspension" >&2; exit 1; }

# shellcheck source=scripts/rank_measure.sh
. "$here/rank_measure.sh"
rank_measure_init "$tmp"

mb() { awk -v b="$1" 'BEGIN{printf "%.1f", b/1e6}'; }
stats() { # values... → "max mean"
    printf '%s\n' "$@" | awk '{s+=$1; if(NR==1||$1>m)m=$1} END{printf "%.0f %.0f", m, s/NR}'
}

rss_check=
rows_out=()
for p in $ranks; do
    scene=$tmp/weak_$p.toml
    nx=$((p * cols))
    "$gen" "$scene" "$seed" $((p * per)) 3 "$nx" "$rows" > /dev/null
    "$bin" check "$scene" --ranks "$p" > "$tmp/check.$p"
    est=$(sed -n 's/^memory: velocities: \([0-9.]*\) MiB per rank.*/\1/p' "$tmp/check.$p")
    if [ -z "$rss_check" ]; then # the executable's own footprint: `depsim check`, 1 rank
        /usr/bin/time -f "%M" -o "$tmp/rss.check" "$bin" check "$scene" > /dev/null
        rss_check=$(( $(tail -n 1 "$tmp/rss.check") * 1024 ))
    fi
    # MPI's own footprint with P processes: `depsim check` on P ranks (mean of ranks >= 1;
    # rank 0 alone on 1 rank).
    rank_rss "$tmp" "$p" /dev/null "$bin" check "$scene"
    chk=("${RANK_RSS[@]:$((p > 1 ? 1 : 0))}")
    read -r _ chkmean <<< "$(stats "${chk[@]}")"
    # Run 1: peak RSS per rank.
    rank_rss "$tmp" "$p" "$tmp/out.$p.json" "$bin" velocities "$scene" --json
    rss=("${RANK_RSS[@]}")
    # Run 2: bytes sent per rank (Open MPI's PML monitoring, one file per rank).
    rank_sent "$tmp" "$p" "$tmp/mon.$p.json" "$bin" velocities "$scene" --json
    sent=("${RANK_SENT[@]}")
    python3 -c "import json,sys; a,b=(json.load(open(f)) for f in sys.argv[1:]); [d.pop('wall_time_seconds') for d in (a,b)]; sys.exit(a!=b)" \
        "$tmp/out.$p.json" "$tmp/mon.$p.json" \
        || { echo "$0: the monitored run's velocities differ" >&2; exit 1; }
    # The middle rank's bytes to its two slab neighbours, and per other rank.
    mid=$((p / 2))
    if [ "$p" -gt 1 ]; then
        read -r nb other <<< "$(awk -v r=$mid -v p="$p" '$1=="E"||$1=="I"{ if ($3==r-1||$3==r+1) nb+=$4; else far+=$4 }
            END{ printf "%.0f %.0f", nb, (p > 3) ? far/(p-3) : 0 }' "$tmp/prof.$mid.prof")"
    else
        nb=0 other=0
    fi
    iters=$(python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print('%d / %d / %d' % (d['electric_interface_iterations'], d['constraint_iterations'], d['stokes_iterations']))" "$tmp/out.$p.json")
    read -r rmax rmean <<< "$(stats "${rss[@]}")"
    read -r smax smean <<< "$(stats "${sent[@]}")"
    width=$(awk -v n="$nx" 'BEGIN{printf "%.1f", n*0.8}')
    height=$(awk -v n="$rows" 'BEGIN{printf "%.1f", n*0.8}')
    rows_out+=("$p|$width x $height|$nx x $rows|$((nx * rows))|$((p * per))|$rmax|$rmean|$est|$smax|$smean|$nb|$other|$chkmean|$iters")
done

echo "scene: chain_suspension OUT $seed \$((P*$per)) 3 \$((P*$cols)) $rows; command: mpirun -np P $(basename "$bin") velocities SCENE --json"
echo "baseline (\`check\`, 1 rank, peak RSS): $(mb "$rss_check") MB"
echo
echo "| ranks | domain (µm) | cells | cells (total) | particles | peak RSS per rank, max (MB) | mean (MB) | \`check\` estimate (MiB) | bytes sent per rank, max (MB) | mean (MB) | rank P/2 to its neighbours (MB) | to each other rank (MB) | \`check\` on P ranks, ranks ≥ 1 (MB) | iterations (interface / constraint / Stokes) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for row in "${rows_out[@]}"; do
    IFS='|' read -r p dom cells tot np rmax rmean est smax smean nb other cm it <<< "$row"
    echo "| $p | $dom | $cells | $tot | $np | $(mb "$rmax") | $(mb "$rmean") | $est | $(mb "$smax") | $(mb "$smean") | $(mb "$nb") | $(mb "$other") | $(mb "$cm") | $it |"
done
echo
IFS='|' read -r _ _ _ _ _ r1max r1mean _ _ _ _ _ c1 _ <<< "${rows_out[0]}"
ref2= ref4=
for row in "${rows_out[@]}"; do
    IFS='|' read -r p _ _ _ _ _ _ _ smax _ _ _ _ _ <<< "$row"
    if [ -z "$ref2" ] && [ "$smax" != 0 ]; then ref2=$row; fi
    if [ -z "$ref4" ] && [ "$p" -ge 4 ]; then ref4=$row; fi
done
IFS='|' read -r p2 _ _ _ _ _ _ _ s2max s2mean _ _ _ _ <<< "${ref2:-0|||||||0|0|||||}"
IFS='|' read -r p4 _ _ _ _ _ _ _ s4max s4mean _ _ _ _ <<< "${ref4:-0|||||||0|0|||||}"
echo "Ratios: RSS to 1 rank; RSS above \`check\` on the same number of ranks (MPI's own footprint removed) to the same on 1 rank; bytes to the smallest run that sends ($p2 ranks) and to the smallest with interior slabs ($p4 ranks)."
echo
echo "| ranks | RSS max / 1 rank | RSS mean / 1 rank | (RSS mean − \`check\` on P ranks) / same on 1 rank | bytes max / $p2 ranks | bytes mean / $p2 ranks | bytes max / $p4 ranks | bytes mean / $p4 ranks |"
echo "|---|---|---|---|---|---|---|---|"
for row in "${rows_out[@]}"; do
    IFS='|' read -r p _ _ _ _ rmax rmean _ smax smean _ _ cm _ <<< "$row"
    awk -v p="$p" -v a="$rmax" -v b="$rmean" -v a1="$r1max" -v b1="$r1mean" -v c="$cm" -v c1="$c1" \
        -v s="$smax" -v t="$smean" -v s2="$s2max" -v t2="$s2mean" -v s4="$s4max" -v t4="$s4mean" '
        function q(x, y) { return (x > 0 && y > 0) ? sprintf("%.2f", x / y) : "–" }
        BEGIN{ printf "| %s | %.2f | %.2f | %.2f | %s | %s | %s | %s |\n", p, a/a1, b/b1, (b-c)/(b1-c1),
               q(s, s2), q(t, t2), q(s, s4), q(t, t4) }'
done
