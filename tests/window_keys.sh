#!/bin/sh
# Run by window_test.sh inside one virtual X server: the explorer driven by
# key presses through XTEST (xdotool), as a user at the keyboard would.
# P writes what is on screen (sylva-NNN.png), F3 hides the figures, H shows
# the key help, ] [ = - change a setting and F5 saves the scene, Esc quits
# with the --screenshot (the picture alone).
# usage: window_keys.sh SYLVA PNGDIFF
set -u
SYLVA=$1
PNGDIFF=$2
fail() { echo "FAIL: $*"; kill "$pid" 2>/dev/null; exit 1; }
timeout -s KILL 300 "$SYLVA" explore --width 480 --height 270 --target-ms 0 --set terrain.resolution=257 \
    --screenshot last.png >keys_out.txt 2>keys_err.txt &
pid=$!
n=0
while [ $n -lt 240 ] && ! grep -q "^explore: W/A/S/D move" keys_out.txt 2>/dev/null; do sleep 0.5; n=$((n + 1)); done
wid=$(xdotool search --sync --onlyvisible --name '^sylva' | head -n 1)
[ -n "$wid" ] || fail "no explorer window: $(cat keys_err.txt)"
xdotool windowfocus --sync "$wid" || fail "cannot focus the window"
# One key, then wait for the line that says the screenshot was written.
shot() {
    xdotool key "$1"
    m=0
    while [ $m -lt 120 ] && ! grep -q "^explore: wrote $2" keys_out.txt; do sleep 0.5; m=$((m + 1)); done
    [ -f "$2" ] || fail "key $1 wrote no $2: $(cat keys_out.txt keys_err.txt)"
}
shot p sylva-001.png
xdotool key F3
shot F12 sylva-002.png
xdotool key h
shot p sylva-003.png
# ] and [ choose a setting (the HUD starts on the wind's top speed), = and -
# change it, F5 saves the scene with the change: it loads again.
xdotool key bracketright bracketleft equal equal F5
m=0
while [ $m -lt 120 ] && ! grep -q "^explore: wrote sylva-001.ini" keys_out.txt; do sleep 0.5; m=$((m + 1)); done
grep -qx "speed_max = 13" sylva-001.ini 2>/dev/null || fail "F5 saved no wind.speed_max = 13: $(cat keys_out.txt keys_err.txt)"
"$SYLVA" wind --scene sylva-001.ini --ticks 2 --csv w.csv >/dev/null 2>w_err.txt || fail "the saved scene: $(cat w_err.txt)"
xdotool key Escape
wait $pid
rc=$?
[ "$rc" -eq 0 ] || fail "explore after Esc exited $rc: $(cat keys_err.txt)"
[ -f last.png ] || fail "Esc wrote no --screenshot"
# The figures sit at the top left: there the HUD's frame differs from the
# frames without it, which agree with each other (only the sway moves).
hud="0,0,200,40"
"$PNGDIFF" sylva-001.png sylva-002.png 12 $hud >d1.txt && fail "no HUD in sylva-001.png (top left differs by $(cat d1.txt))"
"$PNGDIFF" sylva-002.png last.png 4 $hud >d2.txt || fail "F3 left figures on screen (top left differs by $(cat d2.txt))"
# The help sits in the middle.
"$PNGDIFF" sylva-002.png sylva-003.png 12 "140,80,200,110" >d3.txt && fail "H showed no help (middle differs by $(cat d3.txt))"
echo "keys: HUD $(cat d1.txt)/255 at the top left, without it $(cat d2.txt), help $(cat d3.txt) in the middle"
