#!/bin/sh
# One fuzzer for a bounded time, as a test.
# Usage: run_fuzzer.sh FUZZER SECONDS WORKDIR CORPUS [FILE...]
# New inputs go to WORKDIR/corpus (which starts with the FILEs: libFuzzer
# reads folders only), findings to WORKDIR/crash-* and the like.
set -eu
fuzzer=$1 seconds=$2 work=$3 corpus=$4
shift 4
mkdir -p "$work/corpus"
for f in "$@"; do cp "$f" "$work/corpus/"; done
exec "$fuzzer" -max_total_time="$seconds" -rss_limit_mb=2560 -timeout=25 -print_final_stats=1 \
    -artifact_prefix="$work/" "$work/corpus" "$corpus"
