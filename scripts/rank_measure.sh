# Sourced by the measurement scripts: what each rank of one MPI run used and sent.
#
#   rank_measure_init DIR          DIR: a scratch directory (writes DIR/wrap.sh)
#   rank_rss DIR N OUT CMD...      runs CMD on N ranks, its stdout into OUT; sets RANK_RSS to
#                                  each rank's peak resident set in bytes (/usr/bin/time %M)
#   rank_sent DIR N OUT CMD...     the same run under Open MPI's PML monitoring; sets
#                                  RANK_SENT to the bytes each rank sent (point-to-point and
#                                  collective messages, records E and I; 0 for a rank that
#                                  sent nothing)
#
# On failure both print the run's stderr and exit the script. /usr/bin/time cannot name a file
# per rank, so each rank runs under a wrapper that does.

rank_measure_init() {
    cat > "$1/wrap.sh" <<'W'
#!/usr/bin/env bash
exec /usr/bin/time -f "%M" -o "$RSS_DIR/rss.$OMPI_COMM_WORLD_RANK" "$@"
W
    chmod +x "$1/wrap.sh"
}

rank_rss() {
    local dir=$1 n=$2 out=$3 r
    shift 3
    rm -f "$dir"/rss.[0-9]*
    RSS_DIR=$dir mpirun --oversubscribe -x RSS_DIR -np "$n" "$dir/wrap.sh" "$@" \
        > "$out" 2> "$dir/err" || { cat "$dir/err" >&2; exit 1; }
    RANK_RSS=()
    for r in $(seq 0 $((n - 1))); do RANK_RSS+=($(( $(tail -n 1 "$dir/rss.$r") * 1024 ))); done
}

rank_sent() {
    local dir=$1 n=$2 out=$3 r
    shift 3
    rm -f "$dir"/prof.*
    mpirun --oversubscribe -np "$n" --mca pml_monitoring_enable 2 \
        --mca pml_monitoring_enable_output 3 --mca pml_monitoring_filename "$dir/prof" \
        "$@" > "$out" 2> "$dir/err" || { cat "$dir/err" >&2; exit 1; }
    RANK_SENT=()
    for r in $(seq 0 $((n - 1))); do
        if [ -f "$dir/prof.$r.prof" ]; then
            RANK_SENT+=($(awk '$1=="E"||$1=="I"{s+=$4} END{printf "%.0f", s}' "$dir/prof.$r.prof"))
        else
            RANK_SENT+=(0)
        fi
    done
}
