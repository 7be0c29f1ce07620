#!/usr/bin/env bash
# Cost of one AC force evaluation against the DC one on the same grid and at the same
# tolerance: `depsim forces --json` of a scene and of the same scene at FREQUENCY (every
# particle at ε_r = 2.5), alternating over REPEAT runs; the medians of the solve's wall time
# (`wall_time_seconds`: geometry, interface solve, Maxwell stress, fields; no process start).
#
#   scripts/ac_cost.sh [-r REPEAT] [-f FREQUENCY] [-b BINARY] SCENE...
#   (defaults 9, 2e5 Hz, target/release/depsim)
set -euo pipefail
repeat=9 frequency=2e5 bin=target/release/depsim
while getopts "r:f:b:" o; do
    case $o in
        r) repeat=$OPTARG ;;
        f) frequency=$OPTARG ;;
        b) bin=$OPTARG ;;
        *) exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ $# -ge 1 ] || { echo "usage: $0 [-r REPEAT] [-f FREQUENCY] [-b BINARY] SCENE..." >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "| scene | DC s | AC s | AC/DC | interface iterations DC, AC | Poisson iterations DC, AC |"
echo "|---|---|---|---|---|---|"
for scene in "$@"; do
    # The AC scene: the frequency under [electric], a permittivity after each particle's
    # conductivity (the scene must not set them already).
    awk -v f="$frequency" '
        /^\[electric\]/ { print; print "frequency = " f; done = 1; next }
        /^\[\[particles\]\]/ { inp = 1 }
        /^\[[a-z]/ && !/^\[\[particles\]\]/ { inp = 0 }
        { print }
        inp && /^conductivity/ { print "relative_permittivity = 2.5" }
        END { if (!done) { print ""; print "[electric]"; print "frequency = " f } }
    ' "$scene" > "$tmp/ac.toml"
    for ((i = 0; i < repeat; i++)); do
        "$bin" forces "$scene" --json > "$tmp/dc.json"
        "$bin" forces "$tmp/ac.toml" --json > "$tmp/ac.json"
        for k in dc ac; do
            python3 -c "import json; d = json.load(open('$tmp/$k.json')); \
print(d['wall_time_seconds'], d['interface_iterations'], d['poisson_iterations'])" >> "$tmp/$k.txt"
        done
    done
    python3 - "$scene" "$tmp/dc.txt" "$tmp/ac.txt" <<'PY'
import statistics, sys
rows = [[list(map(float, l.split())) for l in open(p)] for p in sys.argv[2:]]
dc, ac = (statistics.median(r[0] for r in rs) for rs in rows)
it = [int(rs[-1][1]) for rs in rows]
po = [int(rs[-1][2]) for rs in rows]
print(f"| {sys.argv[1]} | {dc:.3f} | {ac:.3f} | {ac / dc:.2f} | {it[0]}, {it[1]} | {po[0]}, {po[1]} |")
PY
    rm -f "$tmp/dc.txt" "$tmp/ac.txt"
done
