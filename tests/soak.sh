#!/bin/sh
# The explorer on a long run: FRAMES frames (default 10000) under Xvfb,
# flying the tour lap after lap through a gale, its resident memory read
# every second. Prints the memory after the first fifth of the run (when
# the caches have filled) and at the end, and fails when it grew by more
# than GROWTH_MB (default 16) or the run failed (a sanitizer build fails it
# on any finding). Not part of ctest: it takes minutes.
# usage: soak.sh SYLVA [FRAMES] [GROWTH_MB]
set -u
SYLVA=$1
FRAMES=${2:-10000}
GROWTH_MB=${3:-16}
command -v xvfb-run >/dev/null 2>&1 || { echo "xvfb-run not installed"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
export XDG_CACHE_HOME="$work/cache"
cat >run.sh <<'EOF'
"$1" explore --tour --frames "$2" --width 320 --height 180 --target-ms 0 \
    --set terrain.resolution=513 --set terrain.size_x_m=1024 \
    --set wind.speed_min=25 --set wind.speed_max=40 --set wind.inc_min=0.5 --set wind.inc_max=2 \
    --set wind.volatility=50 >out.txt 2>err.txt &
pid=$!
while kill -0 $pid 2>/dev/null; do
    awk '/^VmRSS/ { print $2 }' /proc/$pid/status >>rss.txt 2>/dev/null
    sleep 1
done
wait $pid
echo $? >rc.txt
EOF
start=$(date +%s)
xvfb-run -a -s "-screen 0 1024x768x24" sh run.sh "$SYLVA" "$FRAMES"
rc=$(cat rc.txt 2>/dev/null || echo 1)
secs=$(( $(date +%s) - start ))
n=$(grep -c . rss.txt 2>/dev/null || echo 0)
if [ "$rc" -ne 0 ] || [ "$n" -lt 10 ]; then
    echo "FAIL: explore exit $rc after ${secs} s, $n memory samples"
    tail -20 err.txt
    exit 1
fi
first=$(sed -n "$(( n / 5 + 1 ))p" rss.txt)
last=$(tail -1 rss.txt)
peak=$(sort -n rss.txt | tail -1)
echo "soak: $FRAMES frames in ${secs} s; resident memory $((first / 1024)) MB after a fifth, $((last / 1024)) MB at the end, peak $((peak / 1024)) MB"
if [ $(( (last - first) / 1024 )) -gt "$GROWTH_MB" ]; then
    echo "FAIL: resident memory grew by $(( (last - first) / 1024 )) MB"
    exit 1
fi
grep -i "error\|runtime error\|Sanitizer" err.txt && { echo "FAIL: the run reported the above"; exit 1; }
exit 0
