#!/usr/bin/env bash
# Runs the same short scenes with two depsim binaries and compares every output: the check
# that a refactoring changed nothing (docs/architecture.md, "Checking a refactoring").
#
#   scripts/compare_outputs.sh [-n "RANKS..."] [-k] BASELINE_BIN NEW_BIN
#
#   -n RANKS  rank counts to run on (default "1 2"); ranks > 1 go through mpirun
#   -k        keep the work directory (printed at the end) instead of deleting it
#
# Scenes (each on every rank count, with both binaries):
#   2c        inputs/default.toml at 128² to t = 0.5 s, HDF5 fields, PNGs and checkpoints on
#   3c        inputs/paper/3c.toml (two ellipses) at 128² to t = 0.3 s, checkpoints on
#   ns        tests/inputs/two_circles.toml (two circles at 96² to t = 0.1 s, checkpoints
#             on) with model = "navier-stokes", as tests/cli_navier_stokes.rs
#   forces    `depsim forces --json` of 2c and 3c (and their forces.h5)
#   velocities `depsim velocities --json` of 2c, 3c and ns
#   tables    `depsim forces` and `depsim velocities` of 2c (the printed tables), `depsim check`
# Compared, baseline against new at each rank count: trajectories.csv, checkpoint_*.bin,
# fields.xmf and the PNGs with cmp; every .h5 with `h5diff --exclude-path /run` (the run
# record holds wall times and the rank count); JSON with its wall-time keys removed; the
# tables with the wall time at the end of their first line removed. The new
# binary's 2-rank outputs are also compared with its 1-rank ones (trajectories, HDF5, JSON).
# Prints one line per comparison and exits 1 if any differs. About 5 minutes on 2 cores.
set -euo pipefail

ranks="1 2" keep=false
while getopts "n:kh" opt; do
    case "$opt" in
        n) ranks="$OPTARG" ;;
        k) keep=true ;;
        h) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "usage: scripts/compare_outputs.sh [-n RANKS] [-k] BASELINE_BIN NEW_BIN" >&2; exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ $# -eq 2 ] || { echo "usage: scripts/compare_outputs.sh [-n RANKS] [-k] BASELINE_BIN NEW_BIN" >&2; exit 2; }
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
base="$(realpath "$1")" new="$(realpath "$2")"
for b in "$base" "$new"; do [ -x "$b" ] || { echo "not an executable: $b" >&2; exit 2; }; done
command -v h5diff > /dev/null || { echo "needs h5diff (hdf5-tools)" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

work=$(mktemp -d "${TMPDIR:-/tmp}/depsim-compare.XXXXXX")
$keep || trap 'rm -rf "$work"' EXIT

# The scenes, with their output directory `out` (relative: each run has its own directory).
scenes="$work/scenes"
mkdir -p "$scenes"
sed -e 's/^cells = .*/cells = [128, 128]/' -e 's/^end = .*/end = 0.5/' \
    -e 's|^directory = .*|directory = "out"|' -e 's/^checkpoint_every = .*/checkpoint_every = 0.25/' \
    "$root/inputs/default.toml" > "$scenes/2c.toml"
sed -e 's/^cells = .*/cells = [128, 128]/' -e 's/^end = .*/end = 0.3/' \
    -e 's|^directory = .*|directory = "out"|' -e 's/^checkpoint_every = .*/checkpoint_every = 0.2/' \
    "$root/inputs/paper/3c.toml" > "$scenes/3c.toml"
# The test scene (tests/inputs/two_circles.toml) in Navier–Stokes mode, without PNGs.
{
    sed 's/^checkpoint_every = 0.05$/checkpoint_every = 0.05\npng = false/' \
        "$root/tests/inputs/two_circles.toml"
    printf '\n[fluid]\nmodel = "navier-stokes"\ndensity = 1000.0\n'
} > "$scenes/ns.toml"

# launch BIN RANKS DIR ARGS...: runs in DIR, stdout to DIR/stdout, stderr to DIR/stderr.
launch() {
    local bin=$1 n=$2 dir=$3
    shift 3
    mkdir -p "$dir"
    local cmd=("$bin")
    [ "$n" -gt 1 ] && cmd=(mpirun --oversubscribe -n "$n" "$bin")
    if ! (cd "$dir" && "${cmd[@]}" "$@" > stdout 2> stderr); then
        echo "FAILED: $bin on $n rank(s) in $dir: $*" >&2
        tail -5 "$dir/stderr" >&2
        exit 1
    fi
}

for which in base new; do
    bin=$base
    [ "$which" = new ] && bin=$new
    for n in $ranks; do
        for s in 2c 3c ns; do
            d="$work/$which/$n/run-$s"
            mkdir -p "$d" && cp "$scenes/$s.toml" "$d/scene.toml"
            launch "$bin" "$n" "$d" run scene.toml
        done
        for s in 2c 3c; do
            d="$work/$which/$n/forces-$s"
            mkdir -p "$d" && cp "$scenes/$s.toml" "$d/scene.toml"
            launch "$bin" "$n" "$d" forces scene.toml --json
        done
        for s in 2c 3c ns; do
            d="$work/$which/$n/velocities-$s"
            mkdir -p "$d" && cp "$scenes/$s.toml" "$d/scene.toml"
            launch "$bin" "$n" "$d" velocities scene.toml --json
        done
        for c in forces velocities check; do
            d="$work/$which/$n/table-$c"
            mkdir -p "$d" && cp "$scenes/2c.toml" "$d/scene.toml"
            launch "$bin" "$n" "$d" "$c" scene.toml
        done
        echo "ran: $which binary on $n rank(s)"
    done
done

# JSON without its wall-time keys, keys sorted: the comparable text of a report.
strip_json() {
    python3 -c '
import json, sys
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if "wall_time" not in k}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
print(json.dumps(strip(json.load(open(sys.argv[1]))), sort_keys=True, indent=1))
' "$1"
}

differ=0
report() { # report STATUS WHAT
    echo "$1  $2"
    [ "$1" = same ] || differ=1
}
same_file() { # same_file A B WHAT
    if cmp -s "$1" "$2"; then report same "$3"; else report DIFFERENT "$3"; fi
}
same_h5() {
    if h5diff --exclude-path /run "$1" "$2" > /dev/null 2>&1; then
        report same "$3"
    else
        report DIFFERENT "$3"
    fi
}
# A printed table without the wall time (`, 1.234 s` ending its first line).
same_table() {
    if cmp -s <(sed '1s/, [0-9.]* s$//' "$1") <(sed '1s/, [0-9.]* s$//' "$2"); then
        report same "$3"
    else
        report DIFFERENT "$3"
    fi
}
same_json() {
    if cmp -s <(strip_json "$1") <(strip_json "$2"); then report same "$3"; else report DIFFERENT "$3"; fi
}

# compare A_ROOT B_ROOT LABEL FULL: every output of A against B (FULL = full: also the
# checkpoints, xmf, PNGs and the check line; for two rank counts these are either written by
# rank 0 alike or name the rank count).
compare() {
    local a=$1 b=$2 label=$3 full=$4
    for s in 2c 3c ns; do
        local ra="$a/run-$s/out" rb="$b/run-$s/out"
        same_file "$ra/trajectories.csv" "$rb/trajectories.csv" "$label run $s trajectories.csv"
        for f in "$ra"/*.h5; do
            [ -e "$f" ] && same_h5 "$f" "$rb/$(basename "$f")" "$label run $s $(basename "$f")"
        done
        if [ "$full" = full ]; then
            for f in "$ra"/checkpoint_*.bin "$ra"/fields.xmf "$ra"/*.png; do
                [ -e "$f" ] && same_file "$f" "$rb/$(basename "$f")" "$label run $s $(basename "$f")"
            done
        fi
        [ "$(ls "$ra" | wc -l)" = "$(ls "$rb" | wc -l)" ] && report same "$label run $s file list" \
            || report DIFFERENT "$label run $s file list"
    done
    for s in 2c 3c; do
        same_json "$a/forces-$s/stdout" "$b/forces-$s/stdout" "$label forces $s JSON"
        same_h5 "$a/forces-$s/out/forces.h5" "$b/forces-$s/out/forces.h5" "$label forces $s forces.h5"
        [ "$full" = full ] && same_file "$a/forces-$s/out/forces.png" "$b/forces-$s/out/forces.png" \
            "$label forces $s forces.png"
    done
    for s in 2c 3c ns; do
        same_json "$a/velocities-$s/stdout" "$b/velocities-$s/stdout" "$label velocities $s JSON"
    done
    for c in forces velocities; do
        same_table "$a/table-$c/stdout" "$b/table-$c/stdout" "$label $c 2c table"
    done
    # `check` names the rank count it validated for.
    [ "$full" = full ] && same_file "$a/table-check/stdout" "$b/table-check/stdout" \
        "$label check 2c line"
    return 0
}

for n in $ranks; do
    compare "$work/base/$n" "$work/new/$n" "baseline/new, $n rank(s):" full
done
first=${ranks%% *}
for n in $ranks; do
    [ "$n" = "$first" ] && continue
    compare "$work/new/$first" "$work/new/$n" "new, $first/$n ranks:" partial
done

$keep && echo "outputs kept in $work"
if [ "$differ" = 0 ]; then
    echo "all outputs identical"
else
    echo "some outputs differ (lines marked DIFFERENT)"
    exit 1
fi
