#!/bin/sh
# The explorer's window path under a virtual X server: it opens a GL 3.3
# window, draws frames and saves the last one. Skipped (77) without xvfb-run.
# Last, a host running GLFW itself keeps it (glfw_host).
# usage: window_test.sh SYLVA PNGINFO PNGDIFF GLFW_HOST
set -u
SYLVA=$1
PNGINFO=$2
PNGDIFF=$3
GLFW_HOST=$4
HERE=$(cd "$(dirname "$0")" && pwd)
command -v xvfb-run >/dev/null 2>&1 || { echo "xvfb-run not installed: skipped"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
# The generated terrain is cached here, not in the user's home.
export XDG_CACHE_HOME="$work/cache"
xvfb-run -a -s "-screen 0 1024x768x24" timeout -s KILL 300 "$SYLVA" explore --frames 8 --width 640 --height 360 \
    --set terrain.resolution=257 --screenshot shot.png >stdout.txt 2>stderr.txt
rc=$?
cat stdout.txt stderr.txt
[ "$rc" -eq 0 ] || { echo "FAIL: explore exited $rc"; exit 1; }
grep -q "rendering with window" stdout.txt || { echo "FAIL: explore did not open a window"; exit 1; }
info=$("$PNGINFO" shot.png) || { echo "FAIL: no screenshot"; exit 1; }
set -- $info
[ "$1" -eq 640 ] && [ "$2" -eq 360 ] || { echo "FAIL: screenshot is $1x$2"; exit 1; }
[ "$5" -gt $(( $3 + 15 )) ] || { echo "FAIL: no sky at the top of the window: $info"; exit 1; }
[ $(( $6 + $7 + $8 )) -lt $(( $3 + $4 + $5 )) ] || { echo "FAIL: no ground at the bottom: $info"; exit 1; }
# The tour flies the bench's circle, the keys' camera set aside.
xvfb-run -a -s "-screen 0 1024x768x24" timeout -s KILL 300 "$SYLVA" explore --tour --frames 3 --width 320 --height 180 \
    --set terrain.resolution=257 --screenshot tour.png >tour_out.txt 2>tour_err.txt ||
    { echo "FAIL: explore --tour: $(cat tour_err.txt)"; exit 1; }
"$PNGINFO" tour.png >/dev/null || { echo "FAIL: no screenshot of the tour"; exit 1; }
# Interrupted (Ctrl-C in its terminal), the explorer draws one more frame
# for its screenshot, closes and says so. Its own output files: the first
# run's key line must not be mistaken for this one's. Every run is bounded,
# so a lost signal fails the test instead of hanging it.
# The explorer's own status is kept in a file: xvfb-run's would also
# count its clean-up of its own temporary folder.
xvfb-run -a -s "-screen 0 1024x768x24" sh -c 'timeout -s KILL 300 "$0" explore --width 320 --height 180 \
    --set terrain.resolution=257 --screenshot int.png >int_out.txt 2>int_err.txt; echo $? >int_rc.txt' "$SYLVA" &
pid=$!
n=0
while [ $n -lt 240 ] && ! grep -q "^explore: W/A/S/D move" int_out.txt 2>/dev/null; do sleep 0.5; n=$((n + 1)); done
pkill -INT -f "^$SYLVA explore --width 320 --height 180" || { echo "FAIL: no explorer to interrupt: $(cat int_err.txt)"; exit 1; }
wait $pid
rc=$(cat int_rc.txt 2>/dev/null || echo none)
[ "$rc" = 130 ] || { echo "FAIL: interrupted explore exited $rc: $(cat int_err.txt)"; exit 1; }
grep -q "explore: interrupted after [1-9][0-9]* frames" int_err.txt || { echo "FAIL: $(cat int_err.txt)"; exit 1; }
"$PNGINFO" int.png >/dev/null || { echo "FAIL: no screenshot when interrupted"; exit 1; }
# Bad flags in the explorer are input errors too.
xvfb-run -a timeout -s KILL 300 "$SYLVA" explore --screenshot nodir/x.png >/dev/null 2>err.txt
[ $? -eq 2 ] || { echo "FAIL: explore with an unwritable screenshot path"; exit 1; }
# Keys, as a user presses them (needs xdotool).
if command -v xdotool >/dev/null 2>&1; then
    xvfb-run -a -s "-screen 0 1024x768x24" sh "$HERE/window_keys.sh" "$SYLVA" "$PNGDIFF" || exit 1
else
    echo "xdotool not installed: the keys are not tried"
fi
xvfb-run -a timeout -s KILL 300 "$GLFW_HOST" || { echo "FAIL: sylva's window disturbed a host's GLFW"; exit 1; }
echo "window test passed: $info"
