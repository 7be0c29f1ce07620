#!/usr/bin/env bash
# The two rigid-body couplings side by side on the scenes that decide the scene default, one
# rank, alternating runs of `depsim velocities SCENE --json`:
#
# - the far scene of scripts/performance.sh (16 circles of 4 µm on a lattice, 300 µm box) at
#   256² (3.41 cells per radius) and 512²;
# - inputs/examples/chains_256.toml (256 particles, 384²).
#
# Prints per scene and coupling the constraint iterations, the relative residual and the
# median evaluation seconds (`wall_time_seconds`: process start left out), and the ratio
# interface / multiblob of the medians.
#
#   scripts/coupling_scenes.sh [REPEAT]      (default 3)
#
# DEPSIM=BINARY runs that binary instead of building this checkout's (for a side by side with
# an earlier build).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
repeat=${1:-3}
if [ -n "${DEPSIM:-}" ]; then
    depsim="$DEPSIM"
else
    cargo build --release --quiet --bin depsim
    depsim="$root/target/release/depsim"
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/depsim-coupling-scenes.XXXXXX")
trap 'rm -rf "$work"' EXIT
# The far scene's generator, from scripts/performance.sh.
source <(sed -n '/^far_scene()/,/^}/p' scripts/performance.sh)

# with_coupling COUPLING < SCENE: the scene with `[fluid] coupling` set.
with_coupling() {
    awk -v c="$1" '
        /^\[fluid\]/ { print; print "coupling = \"" c "\""; done = 1; next }
        /^\[\[particles\]\]/ && !done { print "[fluid]"; print "coupling = \"" c "\""; done = 1 }
        { print }'
}

json() { # FILE KEY
    sed -n "s/.*\"$2\": *\([0-9.e+-]*\).*/\1/p" "$1" | head -n 1
}

median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }

for c in interface multiblob; do
    far_scene 16 256 | with_coupling "$c" > "$work/far256-$c.toml"
    far_scene 16 512 | with_coupling "$c" > "$work/far512-$c.toml"
    with_coupling "$c" < inputs/examples/chains_256.toml > "$work/chains-$c.toml"
done

echo "| scene | coupling | constraint iterations | residual | evaluation s (median of $repeat) |"
echo "|---|---|---|---|---|"
for s in far256 far512 chains; do
    for r in $(seq "$repeat"); do
        for c in interface multiblob; do
            if "$depsim" velocities "$work/$s-$c.toml" --json > "$work/$s-$c-$r.json" 2> "$work/$s-$c.err"; then
                json "$work/$s-$c-$r.json" wall_time_seconds >> "$work/$s-$c.secs"
            else
                echo "failed: $(tail -n 1 "$work/$s-$c.err")" > "$work/$s-$c.secs"
            fi
        done
    done
    for c in interface multiblob; do
        f="$work/$s-$c-1.json"
        if [ -s "$f" ]; then
            med=$(median < "$work/$s-$c.secs")
            echo "$med" > "$work/$s-$c.med"
            echo "| $s | $c | $(json "$f" constraint_iterations) | $(json "$f" constraint_residual) | $med |"
        else
            echo "| $s | $c | $(cat "$work/$s-$c.secs") | | |"
        fi
    done
done
echo
echo "| scene | interface / multiblob, evaluation s |"
echo "|---|---|"
for s in far256 far512 chains; do
    if [ -s "$work/$s-interface.med" ] && [ -s "$work/$s-multiblob.med" ]; then
        echo "| $s | $(awk -v a="$(cat "$work/$s-interface.med")" -v b="$(cat "$work/$s-multiblob.med")" 'BEGIN {printf "%.2f", a / b}') |"
    fi
done
