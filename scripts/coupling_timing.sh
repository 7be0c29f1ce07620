#!/usr/bin/env bash
# The default scene by each rigid-body coupling, side by side on this machine, one rank:
# inputs/default.toml (case 2c, 256²) with `[fluid] coupling = "interface"` and `"multiblob"`,
#
# - `depsim velocities SCENE --json`, REPEAT runs each, alternating: the median of the reported
#   `wall_time_seconds` (the evaluation; process start left out) and of the whole process;
# - `depsim run SCENE` to t = END s with field and picture outputs off, RUNS runs each,
#   alternating: the median whole-process wall time and the step count;
#
# and the ratios interface / multiblob, with the velocities of each.
#
#   scripts/coupling_timing.sh [REPEAT [RUNS [END]]]      (defaults 7, 3, 1.0)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
repeat=${1:-7} runs=${2:-3} end=${3:-1.0}
cargo build --release --quiet --bin depsim
depsim="$root/target/release/depsim"
work=$(mktemp -d "${TMPDIR:-/tmp}/depsim-coupling.XXXXXX")
trap 'rm -rf "$work"' EXIT
python3 - "$work" "$end" <<'PY'
import sys
work, end = sys.argv[1], sys.argv[2]
text = open("inputs/default.toml").read()
assert 'net_flux = "free"\n' in text and "end = 5.0\n" in text and 'directory = "out/default"\n' in text
for c in ("interface", "multiblob"):
    t = text.replace('net_flux = "free"\n', f'net_flux = "free"\ncoupling = "{c}"\n')
    open(f"{work}/{c}.toml", "w").write(t)
    t = (t.replace("end = 5.0\n", f"end = {end}\n")
          .replace('directory = "out/default"\n', f'directory = "{work}/out-{c}"\nfields = false\npng = false\n')
          .replace("checkpoint_every = 1.0\n", ""))
    open(f"{work}/{c}-run.toml", "w").write(t)
PY
now() { date +%s.%N; }
for ((r = 0; r < repeat; r++)); do
    for c in interface multiblob; do
        t0=$(now)
        "$depsim" velocities "$work/$c.toml" --json > "$work/$c.$r.json"
        t1=$(now)
        echo "velocities $c $(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_time_seconds'])" "$work/$c.$r.json") $(echo "$t1 - $t0" | bc -l)" >> "$work/times"
    done
done
for ((r = 0; r < runs; r++)); do
    for c in interface multiblob; do
        rm -rf "$work/out-$c"
        t0=$(now)
        "$depsim" run "$work/$c-run.toml" > "$work/$c.run.log" 2>&1
        t1=$(now)
        steps=$(($(wc -l < "$work/out-$c/trajectories.csv") - 1))
        echo "run $c $steps $(echo "$t1 - $t0" | bc -l)" >> "$work/times"
    done
done
python3 - "$work" "$repeat" "$runs" "$end" <<'PY'
import json, statistics, sys
work, repeat, runs, end = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
rows = [l.split() for l in open(f"{work}/times")]
med = lambda kind, c, i: statistics.median(float(r[i]) for r in rows if r[0] == kind and r[1] == c)
cs = ("interface", "multiblob")
print(f"inputs/default.toml (case 2c, 256^2), one rank, alternating runs, medians")
print(f"| coupling | velocities: evaluation s | velocities: process s | run to t = {end} s: process s | trajectory rows |")
print("|---|---|---|---|---|")
for c in cs:
    print(f"| {c} | {med('velocities', c, 2):.3f} | {med('velocities', c, 3):.3f} | {med('run', c, 3):.2f} | {med('run', c, 2):.0f} |")
print(f"| interface / multiblob | {med('velocities', cs[0], 2) / med('velocities', cs[1], 2):.2f} | "
      f"{med('velocities', cs[0], 3) / med('velocities', cs[1], 3):.2f} | {med('run', cs[0], 3) / med('run', cs[1], 3):.2f} | |")
print(f"({repeat} velocity evaluations and {runs} runs per coupling)")
for c in cs:
    d = json.load(open(f"{work}/{c}.{repeat - 1}.json"))
    print(c, [(p["velocity"], p["angular_velocity"]) for p in d["particles"]])
PY
