#!/bin/sh
# The sylva program as a user meets it: good runs, and every kind of bad
# input answered by exit status 2, one line on stderr naming the culprit,
# and no output file left behind.
# usage: cli_test.sh SYLVA MAKE_INPUTS PNGINFO DATA_DIR
set -u
SYLVA=$1
MAKE_INPUTS=$2
PNGINFO=$3
DATA=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
"$MAKE_INPUTS" . || exit 1
# The generated terrain is cached here, not in the user's home.
export XDG_CACHE_HOME="$work/cache"
fails=0
checks=0

fail() {
    echo "FAIL: $*"
    fails=$((fails + 1))
}

# expect_bad WANT ARGS...: exit 2, one stderr line containing WANT, no
# out.png or out.csv and no temporary beside them.
expect_bad() {
    want=$1
    shift
    checks=$((checks + 1))
    rm -f out.png out.png.tmp.* out.csv out.csv.tmp.*
    "$SYLVA" "$@" >stdout.txt 2>stderr.txt
    rc=$?
    lines=$(wc -l <stderr.txt)
    if [ "$rc" -ne 2 ]; then
        fail "sylva $*: exit $rc, want 2: $(cat stderr.txt)"
    elif [ "$lines" -ne 1 ]; then
        fail "sylva $*: $lines lines on stderr: $(cat stderr.txt)"
    elif ! grep -qF -- "$want" stderr.txt; then
        fail "sylva $*: stderr lacks '$want': $(cat stderr.txt)"
    elif ! grep -q '^sylva: ' stderr.txt; then
        fail "sylva $*: stderr does not start with 'sylva: '"
    fi
    if ls out.png out.png.tmp.* out.csv out.csv.tmp.* >/dev/null 2>&1; then
        fail "sylva $*: left an output file"
    fi
}

# expect_png FILE W H [snowy]: a picture of that size with a blue sky above
# and darker ground below (snowy: the ground may be bright snow, so only
# the sky is checked).
expect_png() {
    checks=$((checks + 1))
    info=$("$PNGINFO" "$1") || { fail "$1 is not a readable PNG"; return; }
    snowy=${4:-}
    set -- "$1" "$2" "$3" $info
    if [ "$4" -ne "$2" ] || [ "$5" -ne "$3" ]; then
        fail "$1 is $4x$5, want $2x$3"
    fi
    # top band: blue over red; bottom band: darker than the top
    if [ "$8" -le $(( $6 + 15 )) ]; then
        fail "$1 has no sky at the top: $info"
    elif [ -z "$snowy" ] && [ $(( $9 + ${10} + ${11} )) -ge $(( $6 + $7 + $8 )) ]; then
        fail "$1 has no land at the bottom: $info"
    fi
}

# ---- good runs -------------------------------------------------------------
checks=$((checks + 1))
"$SYLVA" --version | grep -q '^sylva [0-9]' || fail "--version"
checks=$((checks + 1))
"$SYLVA" --help | grep -q 'usage: sylva' || fail "--help"
expect_bad "--version takes no arguments" --version extra
# Each command's --help lists exactly the flags it takes: every flag the
# program knows (all are in the global --help) is in the command's help
# if and only if the command does not call it unknown.
all_flags=$("$SYLVA" --help | grep -o -- '--[a-z][a-z-]*' | sort -u)
for cmd in render explore bench scatter wind; do
    checks=$((checks + 1))
    "$SYLVA" $cmd --help >help.txt 2>stderr.txt || fail "$cmd --help: exit $?: $(cat stderr.txt)"
    grep -q "^usage: sylva $cmd" help.txt || fail "$cmd --help does not start with its usage"
    for flag in $all_flags; do
        "$SYLVA" $cmd "$flag=x" --no-such-flag >/dev/null 2>stderr.txt
        if grep -q -- "unknown option '$flag'" stderr.txt; then takes=0; else takes=1; fi
        if grep -q -- "$flag\([^a-z-]\|\$\)" help.txt; then listed=1; else listed=0; fi
        [ "$takes" = "$listed" ] || fail "$cmd: $flag is taken: $takes, listed in its --help: $listed"
    done
done

"$SYLVA" render --out t.png >stdout.txt 2>stderr.txt || fail "render: $(cat stderr.txt)"
expect_png t.png 1280 720
grep -q 'rendering with egl\|rendering with osmesa' stdout.txt || fail "render does not say which backend"
[ -s stderr.txt ] && fail "render wrote to stderr: $(cat stderr.txt)"

"$SYLVA" render --set scene.plants=off --backend osmesa --width 320 --height 200 --out o.png >/dev/null || fail "render --backend osmesa"
expect_png o.png 320 200
"$SYLVA" render --set scene.plants=off --backend=egl --width=320 --height=200 --out=e.png --lod full >/dev/null || fail "render --backend egl"
expect_png e.png 320 200
# A real DEM stretched to 20 km and 1500 m, by flags and by scene file.
"$SYLVA" render --set scene.plants=off --terrain dem16.png --set terrain.height_max_m=1500 --set terrain.size_x_m=20000 \
    --width 320 --height 180 --out dem.png >stdout.txt || fail "render dem16.png"
grep -q '20000x15000 m' stdout.txt || fail "DEM size: $(cat stdout.txt)"
expect_png dem.png 320 180 snowy
"$SYLVA" render --set scene.plants=off --scene dem.ini --width 320 --height 180 --out dem2.png >/dev/null || fail "render --scene dem.ini"
checks=$((checks + 1))
cmp -s dem.png dem2.png || fail "scene file and flags give different pictures"
for f in dem.pgm good.asc; do
    "$SYLVA" render --set scene.plants=off --terrain "$f" --width 160 --height 90 --out "$f.png" >/dev/null 2>stderr.txt ||
        fail "render --terrain $f: $(cat stderr.txt)"
    checks=$((checks + 1))
done
"$SYLVA" render --set scene.plants=off --terrain dem.r16 --set terrain.raw_width=257 --width 160 --height 90 --out r16.png \
    >/dev/null 2>stderr.txt || fail "render --terrain dem.r16: $(cat stderr.txt)"
checks=$((checks + 1))
cmp -s r16.png dem.pgm.png || fail "the same DEM as .r16 and .pgm renders differently"
"$SYLVA" render --set scene.plants=off --terrain good.asc --width 160 --height 90 --out asc.png >stdout.txt
grep -q '100x75 m, heights 490.0..560.0 m' stdout.txt || fail "asc size and heights: $(cat stdout.txt)"
checks=$((checks + 1))
"$SYLVA" render --set scene.plants=off --camera 1000,400,1500,0,-10 --width 160 --height 90 --out cam.png >stdout.txt ||
    fail "render --camera"
grep -q 'camera 1000.0,400.0,1500.0,0.0,-10.0' stdout.txt || fail "camera not used: $(cat stdout.txt)"
# With no command and no display, sylva renders the default scene to forest.png.
mkdir -p noargs
(cd noargs && env -u DISPLAY -u WAYLAND_DISPLAY "$SYLVA" >/dev/null) || fail "sylva with no arguments"
expect_png noargs/forest.png 1280 720

# The generated terrain, each variant's LOD1 choice, the impostors and the
# ground's light are kept in $XDG_CACHE_HOME/sylva (by the default runs
# above) and taken from it again; --no-cache neither takes nor keeps them.
checks=$((checks + 4))
for kind in terrain lod1 impostor sun sky; do
    ls cache/sylva/$kind-*.bin >/dev/null 2>&1 || fail "no $kind kept in the cache: $(ls -R cache)"
done
"$SYLVA" render --width 64 --height 36 --out cached.png >stdout.txt 2>stderr.txt || fail "render: $(cat stderr.txt)"
grep -q "impostors of 4 of 4 species from the cache" stdout.txt ||
    fail "the impostors were not taken from the cache: $(cat stdout.txt)"
"$SYLVA" scatter --out cached.csv >stdout.txt 2>stderr.txt || fail "scatter: $(cat stderr.txt)"
grep -q "terrain 1025x1025 from the cache" stdout.txt || fail "the default terrain was not taken from the cache: $(cat stdout.txt)"
mv cache cache.kept
"$SYLVA" scatter --no-cache --set terrain.seed=5 --set terrain.resolution=129 --out cached.csv >/dev/null 2>stderr.txt ||
    fail "scatter --no-cache: $(cat stderr.txt)"
[ ! -e cache ] || fail "--no-cache kept: $(ls -R cache)"
mv cache.kept cache

# The cache folder is kept under SYLVA_CACHE_MAX_MB: what was used longest
# ago goes; a bad limit is bad input.
checks=$((checks + 2))
cp -R cache cache.limited
SYLVA_CACHE_MAX_MB=1 XDG_CACHE_HOME="$work/cache.limited" "$SYLVA" scatter --set terrain.seed=9 \
    --set terrain.resolution=129 --out limited.csv >/dev/null 2>stderr.txt || fail "scatter under a 1 MiB cache: $(cat stderr.txt)"
newest=$(ls -t cache.limited/sylva/*.bin | head -n 1)
rest=$(ls cache.limited/sylva/*.bin | grep -vxF "$newest" | xargs cat | wc -c)
[ "$rest" -le 1048576 ] || fail "SYLVA_CACHE_MAX_MB=1 left $rest bytes besides the newest entry"
[ "$(ls cache.limited/sylva/*.bin | wc -l)" -lt "$(ls cache/sylva/*.bin | wc -l)" ] || fail "SYLVA_CACHE_MAX_MB=1 removed nothing"
rm -rf cache.limited limited.csv
export SYLVA_CACHE_MAX_MB=lots
expect_bad "SYLVA_CACHE_MAX_MB 'lots'" render --width 64 --height 36 --out out.png
unset SYLVA_CACHE_MAX_MB

# One plant's sheet: four sides at LOD0 over LOD1, with triangle counts.
"$SYLVA" render --species pine --width 640 --height 360 --out pine.png >stdout.txt 2>stderr.txt ||
    fail "render --species pine: $(cat stderr.txt)"
grep -Eq 'pine, .* m tall.*LOD0 [0-9]+ triangles, LOD1 [0-9]+ triangles, silhouette agreement (0\.8[5-9]|0\.9[0-9]|1\.00)\)' \
    stdout.txt || fail "species sheet: $(cat stdout.txt)"
expect_png pine.png 640 360
"$SYLVA" render --species builtin:grass --width 320 --height 180 --out grass.png >/dev/null || fail "render --species builtin:grass"
checks=$((checks + 1))
"$SYLVA" render --scene "$DATA/birch.ini" --species birch --width 320 --height 180 --out birch.png >stdout.txt \
    2>stderr.txt || fail "render the birch: $(cat stderr.txt)"
grep -q '9.5 m tall' stdout.txt || fail "birch height: $(cat stdout.txt)"
grep -q "material 'Birch_Leaves' names no texture; bound .*/Birch_Leaves_Green.png" stdout.txt ||
    fail "the birch's leaves found no image named after them: $(cat stdout.txt)"
checks=$((checks + 2))

# Scatter: placement with timings, CSV and .svi files, a map; files load back.
S="--set terrain.resolution=257"
"$SYLVA" scatter $S --out s.csv --map m.png >stdout.txt 2>stderr.txt || fail "scatter: $(cat stderr.txt)"
grep -q 'placement on [0-9]* cores' stdout.txt || fail "scatter reports no stages: $(cat stdout.txt)"
grep -q 'bytes per plant' stdout.txt || fail "scatter reports no bytes per plant"
checks=$((checks + 2))
[ "$(head -1 s.csv)" = "species,x,y,z,yaw_deg,scale" ] || fail "scatter CSV header"
checks=$((checks + 1))
[ "$(wc -l <s.csv)" -gt 1000 ] || fail "scatter placed too few plants: $(wc -l <s.csv)"
"$PNGINFO" m.png >/dev/null || fail "scatter map is not a PNG"
"$SYLVA" scatter $S --out s.svi >/dev/null 2>stderr.txt || fail "scatter --out s.svi: $(cat stderr.txt)"
"$SYLVA" scatter $S --instances s.csv --out back.svi >/dev/null 2>stderr.txt || fail "CSV to svi: $(cat stderr.txt)"
grep -q "off this scene's ground" stderr.txt && fail "plants on their own terrain said to be off it: $(cat stderr.txt)"
# Plants read onto another terrain (another seed) are said to stand off its ground.
"$SYLVA" scatter $S --seed 9 --instances s.csv --out other.svi >/dev/null 2>stderr.txt || fail "CSV on seed 9: $(cat stderr.txt)"
grep -q "warning: [0-9]* of [0-9]* plants in s.csv stand more than 1 m off this scene's ground" stderr.txt ||
    fail "plants off the ground not said: $(cat stderr.txt)"
checks=$((checks + 2))
"$SYLVA" scatter $S --instances back.svi --out back.csv >/dev/null 2>stderr.txt || fail "svi to CSV: $(cat stderr.txt)"
checks=$((checks + 1))
# CSV -> svi -> CSV: the same plants to the stored precision (a millimetre, 0.1 degree, 1/255 of the scale range).
awk -F, 'NR == FNR { a[FNR] = $0; next }
    { split(a[FNR], o, ","); if (o[1] != $1 || (o[2] - $2) ^ 2 > 1e-6 || (o[3] - $3) ^ 2 > 1e-6 || (o[4] - $4) ^ 2 > 1e-6 ||
      ((o[5] - $5 + 540) % 360 - 180) ^ 2 > 0.01 || (o[6] - $6) ^ 2 > 1e-5) bad++ }
    END { exit bad > 0 || FNR < 2 }' s.csv back.csv || fail "CSV -> svi -> CSV changed plants"
"$SYLVA" render $S --instances s.svi --width 320 --height 180 --out inst.png >stdout.txt 2>stderr.txt ||
    fail "render --instances: $(cat stderr.txt)"
grep -q 'loaded [0-9]* plants from s.svi' stdout.txt || fail "render did not load the instances: $(cat stdout.txt)"
expect_png inst.png 320 180
head -c 1000 s.svi >cut.svi
expect_bad "cut.svi: truncated or corrupted" render $S --instances cut.svi --out out.png
expect_bad "s.svi: made for another scene" render --set terrain.resolution=129 --instances s.svi --out out.png
expect_bad "--instances 'x.txt'" render --instances x.txt --out out.png
expect_bad "needs --out F.csv|F.svi and/or --map F.png" scatter $S
expect_bad "--out 'x.png': must be a .csv or .svi" scatter $S --out x.png
expect_bad "species.pine.mask: " scatter $S --set species.pine.mask=nomask.png --out out.csv
expect_bad "species.pine.density_per_ha = '0'" scatter $S --set species.pine.density_per_ha=0 --out out.csv
expect_bad "species.pine.slope_min_deg = 50, slope_max_deg = 38" scatter $S --set species.pine.slope_min_deg=50 --out out.csv
printf 'species,x,y,z,yaw_deg,scale\npine,1,2,3,4\n' >short.csv
expect_bad "short.csv:2: column 6 is not a number" scatter $S --instances short.csv --out out.svi
printf 'species,x,y,z,yaw_deg,scale\npine,1,2,3,4,1,9\n' >long.csv
expect_bad "long.csv:2: more than the six columns" scatter $S --instances long.csv --out out.svi
printf 'species,x,y,z,yaw_deg,scale\ngrass,1,2,3,4,1\n' >grass.csv
expect_bad "grass.csv: grass is ground cover" scatter $S --instances grass.csv --out out.svi
# Scene files: a key or a section given twice, text after a header.
printf '[terrain]\nresolution = 65\nresolution = 129\n' >twice.ini
expect_bad "twice.ini:3: terrain.resolution is set twice (first at twice.ini:2)" scatter --scene twice.ini --out out.csv
printf '[terrain]\nresolution = 65\n[wind]\n[terrain]\n' >again.ini
expect_bad "again.ini:4: section [terrain] again (first at line 1)" scatter --scene again.ini --out out.csv
printf '[terrain] x\nresolution = 65\n' >junk.ini
expect_bad "junk.ini:1: text after the section's ']'" scatter --scene junk.ini --out out.csv
# A model in the wrong units, an output that is a directory.
printf 'v 0 0 0\nv 50000 0 0\nv 0 90000 0\nf 1 2 3\n' >huge.obj
expect_bad "species.x: the model stands 9e+04 m tall" scatter $S --set species.x.model=huge.obj --out out.csv
mkdir -p dir.png
expect_bad "dir.png: is a directory" render $S --out dir.png
rmdir dir.png

# Bench: a few frames of each mode, figures in JSON.
for m in sylva instanced naive; do
    "$SYLVA" bench $S --set scene.cell_m=32 --frames 2 --width 160 --height 90 --mode $m --json "b_$m.json" \
        >stdout.txt 2>stderr.txt || fail "bench --mode $m: $(cat stderr.txt)"
    grep -q "\"mode\": \"$m\"" "b_$m.json" && grep -q '"fps": [0-9]' "b_$m.json" || fail "bench $m JSON: $(cat "b_$m.json")"
    checks=$((checks + 1))
done
grep -q '"plants_impostor": 0.0' b_sylva.json && fail "bench sylva drew no impostors"
grep -q '"plants_impostor": 0.0' b_instanced.json || fail "bench instanced drew impostors"
checks=$((checks + 2))
# The 95th percentile by nearest rank: of 2 frames the slower, never below the median.
grep -q '95th percentile [0-9.]* ms (rank 2 of 2 frames), [0-9.]*x the median' stdout.txt || fail "bench p95 rank: $(cat stdout.txt)"
grep -q '"frame_ms": \[[0-9.]*[1-9][0-9.]*, [0-9.]*\]' b_sylva.json &&
    grep -q '"frame_cpu_ms": \[[0-9.]*, [0-9.]*\]' b_sylva.json || fail "bench JSON per-frame times: $(cat b_sylva.json)"
awk -F'[:,]' '/"frame_ms_median"/ { m = $2 } /"frame_ms_p95"/ { p = $2 } END { exit !(p + 0 >= m + 0 && p != "") }' \
    b_naive.json || fail "bench p95 below the median: $(cat b_naive.json)"
# One lap of the 2048 m world's tour (radius 614.4 m) in 2 frames.
grep -q '; the tour flies 1930.2 m a frame$' stdout.txt && grep -q '"tour_m_per_frame": 1930.19' b_naive.json ||
    fail "bench tour speed: $(head -1 stdout.txt)"
checks=$((checks + 3))
# A small scene for --sweep and --compare.
T="--set terrain.resolution=129 --set terrain.size_x_m=512 --set terrain.size_z_m=512 --width 160 --height 90"
# --sweep: worlds grown to hold the trees asked for; each a row and a JSON entry.
"$SYLVA" bench $T --sweep trees=1000,4000 --frames 2 --json sweep.json >stdout.txt 2>stderr.txt ||
    fail "bench --sweep: $(cat stderr.txt)"
grep -Eq '^ +1000 +[0-9]+ +[0-9]+x[0-9]+ +[0-9]+ ' stdout.txt && grep -Eq '^ +4000 +[0-9]+ ' stdout.txt ||
    fail "bench --sweep rows: $(cat stdout.txt)"
[ "$(grep -c '"trees_wanted": ' sweep.json)" -eq 2 ] && grep -q '"frame_ms_median": [0-9.]*, "frame_cpu_ms_median"' sweep.json ||
    fail "bench --sweep JSON: $(cat sweep.json)"
# Four times the trees, twice the world's side: its tour flies twice as fast.
sed -n 's/.*"tour_m_per_frame": \([0-9.]*\).*/\1/p' sweep.json | awk 'NR == 1 { a = $1 } NR == 2 { b = $1 }
    END { exit !(a > 0 && b > 1.99 * a && b < 2.01 * a) }' || fail "bench --sweep tour speeds: $(cat sweep.json)"
checks=$((checks + 3))
# --camera holds one view: every frame draws the ground render draws there
# (the same terrain triangles), and the header and JSON say where.
C=256,330,400,20,-25
"$SYLVA" render $T --camera $C --out held.png >render.txt 2>stderr.txt || fail "render --camera: $(cat stderr.txt)"
"$SYLVA" bench $T --camera $C --frames 3 --json held.json >stdout.txt 2>stderr.txt || fail "bench --camera: $(cat stderr.txt)"
tris=$(sed -n 's/.*; \([0-9]*\) terrain triangles at .*/\1/p' render.txt)
[ -n "$tris" ] && grep -q " $tris terrain triangles (error" stdout.txt ||
    fail "bench --camera drew other ground than render: $(cat render.txt) $(cat stdout.txt)"
grep -q '; the camera held at 256.0,330.0,400.0,20.0,-25.0$' stdout.txt &&
    grep -q '"camera": \[256.0000, 330.0000, 400.0000, 20.0000, -25.0000\]' held.json &&
    grep -q '"tour_m_per_frame": 0.0000' held.json || fail "bench --camera header or JSON: $(head -1 stdout.txt)"
checks=$((checks + 2))
expect_bad "--camera '1,2': only 2 values" bench --camera 1,2
expect_bad "--sweep: flies the sylva mode at the scene's settings; not with --camera" bench --sweep trees=100 --camera $C
# --compare: four modes on one small scene, naive capped at 3 frames (instanced at 5).
"$SYLVA" bench $T --compare --frames 4 --json cmp.json >stdout.txt 2>stderr.txt || fail "bench --compare: $(cat stderr.txt)"
for m in sylva instanced naive bare; do
    grep -q "^  $m  *median  *[0-9.]* ms, mean" stdout.txt || fail "bench --compare lacks $m: $(cat stdout.txt)"
    grep -q "^    \"$m\": {\"frames\": [0-9]*, \"frame_ms_median\": [0-9.]*, \"frame_ms_mean\": [0-9.]*, \"frame_ms_p95\": [0-9.]*" \
        cmp.json || fail "bench --compare JSON lacks $m: $(cat cmp.json)"
    checks=$((checks + 2))
done
# Sylva and the bare terrain fly side by side, a frame of each in turn; the
# baselines on their own after them.
grep -q "^bench sylva+bare: 4/4 frames, running median [0-9.]* ms, [0-9.]* ms" stderr.txt &&
    grep -q "^bench instanced: [0-9]*/[0-9]* frames, running median" stderr.txt &&
    grep -q "^bench naive: [0-9]*/[0-9]* frames, running median" stderr.txt || fail "bench --compare progress: $(cat stderr.txt)"
grep -q 'sylva/bare [0-9.]*x (flown side by side)' stdout.txt || fail "bench --compare pairing: $(cat stdout.txt)"
# The 512 m world's lap in 4 frames.
grep -q '^bench --compare: .*; the tour flies 241.3 m a frame$' stdout.txt || fail "bench --compare tour: $(cat stdout.txt)"
checks=$((checks + 3))
grep -q 'naive .*(capped' stdout.txt && grep -q '"naive": {"frames": 3,' cmp.json || fail "naive not capped: $(cat stdout.txt)"
grep -q '"bare": {"frames": 4,.*"plant_triangles": 0,' cmp.json || fail "bare drew plants: $(cat cmp.json)"
grep -q 'naive/sylva [0-9.]*x (over the first 3 frames of each), instanced/sylva [0-9.]*x (first 4), sylva/bare [0-9.]*x' stdout.txt ||
    fail "bench --compare ratios: $(cat stdout.txt)"
grep -q '^  "mode": "sylva",' cmp.json && grep -q '"frame_ms_median": [0-9]' cmp.json && grep -q '"ratios": {' cmp.json ||
    fail "bench --compare JSON top level: $(cat cmp.json)"
# CPU time of all threads per frame: a software rasteriser's frame keeps
# its own threads busy, so some CPU went into every frame.
grep -q 'ratios of CPU medians: naive/sylva [0-9.]*x, sylva/bare [0-9.]*x' stdout.txt &&
    grep -q '"sylva": {[^}]*"frame_cpu_ms_median": [0-9.]*[1-9]' cmp.json ||
    fail "bench --compare CPU times: $(cat stdout.txt) $(cat cmp.json)"
checks=$((checks + 5))
# --lod-scale reaches the plants: longer LOD bands, more triangles.
for x in 0.2 4; do
    "$SYLVA" bench $T --frames 1 --lod-scale $x --json "lod_$x.json" >/dev/null 2>stderr.txt || fail "bench --lod-scale $x: $(cat stderr.txt)"
done
awk -F'[:,]' '/"plant_triangles"/ { t[FILENAME] = $2 } /"lod_scale"/ { l[FILENAME] = $2 }
    END { exit !(t["lod_4.json"] > 2 * t["lod_0.2.json"] && l["lod_4.json"] == 4 && l["lod_0.2.json"] == 0.2) }' \
    lod_0.2.json lod_4.json || fail "--lod-scale changes nothing: $(cat lod_0.2.json lod_4.json)"
"$SYLVA" render $T --set scene.lod_scale=0.2 --out lod1.png >stdout.txt 2>&1 || fail "render scene.lod_scale"
a=$(sed -n 's/.*impostors, \([0-9]*\) triangles.*/\1/p' stdout.txt)
"$SYLVA" render $T --set scene.lod_scale=0.2 --lod-scale 4 --out lod2.png >stdout.txt 2>&1 || fail "render --lod-scale"
b=$(sed -n 's/.*impostors, \([0-9]*\) triangles.*/\1/p' stdout.txt)
[ -n "$a" ] && [ -n "$b" ] && [ "$b" -gt $((2 * a)) ] || fail "render --lod-scale over scene.lod_scale: $a and $b triangles"
# scene.terrain_error_px reaches the ground: a coarser error, fewer triangles.
"$SYLVA" bench $T --frames 1 --set scene.terrain_error_px=12 --json err_12.json >/dev/null 2>stderr.txt ||
    fail "bench scene.terrain_error_px: $(cat stderr.txt)"
awk -F'[:,]' '/"terrain_triangles"/ { t[FILENAME] = $2 } /"terrain_error_px"/ { e[FILENAME] = $2 }
    END { exit !(2 * t["err_12.json"] < t["lod_4.json"] && e["err_12.json"] == 12 && e["lod_4.json"] == 3) }' \
    lod_4.json err_12.json || fail "scene.terrain_error_px changes nothing: $(cat lod_4.json err_12.json)"
checks=$((checks + 3))
# --target-ms: the controller runs and reports where it rested, in text and JSON.
"$SYLVA" bench $T --frames 12 --target-ms 20 --json tgt.json >stdout.txt 2>stderr.txt || fail "bench --target-ms: $(cat stderr.txt)"
grep -q '^  target 20.0 ms: .*; lod_scale [0-9.]*, terrain error [0-9.]* px, smoothed [0-9.]* ms' stdout.txt ||
    fail "bench --target-ms report: $(cat stdout.txt)"
grep -q '"target": {"target_ms": 20.0000, "state": "\(seeking\|settled\|too_slow\|too_fast\)", "reached": \(true\|false\),' tgt.json ||
    fail "bench --target-ms JSON: $(cat tgt.json)"
checks=$((checks + 2))
"$SYLVA" bench $S --instances s.svi --frames 1 --width 64 --height 36 >stdout.txt 2>stderr.txt ||
    fail "bench --instances: $(cat stderr.txt)"
grep -q 'loaded [0-9]* plants from s.svi' stdout.txt || fail "bench did not load the instances"
checks=$((checks + 1))
# --png-every keeps frames 1, K+1, ...: 3 frames every 2 keep the 1st and 3rd.
rm -f bench-sylva-*.png
"$SYLVA" bench $T --frames 3 --png-every 2 >stdout.txt 2>stderr.txt || fail "bench --png-every: $(cat stderr.txt)"
[ -s bench-sylva-0001.png ] && [ -s bench-sylva-0003.png ] && [ ! -e bench-sylva-0002.png ] ||
    fail "bench --png-every 2 kept: $(ls bench-sylva-*.png 2>&1)"
grep -q 'kept frame 3 as bench-sylva-0003.png' stderr.txt || fail "bench --png-every did not say: $(cat stderr.txt)"
checks=$((checks + 2))
expect_bad "--png-every '0'" bench --png-every 0
expect_bad "--sweep 'trees=5'" bench --sweep trees=5
expect_bad "--sweep 'forest=100'" bench --sweep forest=100
expect_bad "--sweep 'trees=100,'" bench --sweep trees=100,
expect_bad "--sweep: flies the sylva mode at the scene's settings; not with --compare" bench --sweep trees=100 --compare
expect_bad "--sweep: grows the procedural terrain" bench --sweep trees=100 --terrain "$DATA/dem/srtm-n45e013-slavnik-512.png"
expect_bad "--mode 'fast': must be sylva, instanced or naive" bench --mode fast
expect_bad "--json 'b.txt'" bench --json b.txt
expect_bad "--frames '0'" bench --frames 0
expect_bad "--mode: --compare runs every mode" bench --compare --mode naive
expect_bad "--target-ms: not with --compare" bench --compare --target-ms 50
expect_bad "--compare: takes no value" bench --compare=yes
expect_bad "unknown option '--compare'" render --compare
for v in 0 0.01 21 abc nan -1 1e400 ""; do
    expect_bad "--lod-scale: scene.lod_scale = '$v': must be a number 0.05..20" render --lod-scale "$v" --out out.png
done
expect_bad "--lod-scale: scene.lod_scale = 'x'" bench --lod-scale x
expect_bad "--lod-scale: scene.lod_scale = '30'" explore --lod-scale 30
expect_bad "--lod-scale" render --lod-scale
expect_bad "--set: scene.lod_scale = '0.01': must be a number 0.05..20" render --set scene.lod_scale=0.01 --out out.png
printf '[scene]\nlod_scale = big\n' >lod.ini
expect_bad "lod.ini:2: scene.lod_scale = 'big'" render --scene lod.ini --out out.png
for v in -1 0.5 10001 abc nan inf 20ms ""; do
    expect_bad "--target-ms '$v': must be milliseconds, 1..10000, or 0 for off" bench --target-ms "$v"
done
expect_bad "--target-ms 'fast'" explore --target-ms fast
expect_bad "--tour and --camera both place the eye" explore --tour --camera 1,2,3,4,5
expect_bad "--tour: takes no value" explore --tour=1
expect_bad "unknown option '--target-ms'" render --target-ms 50

# The explorer on a software rasteriser holds a frame time by default,
# starting from a lod_scale the user gave; --target-ms 0 turns it off.
if command -v xvfb-run >/dev/null 2>&1; then
    X="--frames 5 --set terrain.resolution=129 --width 160 --height 90"
    xvfb-run -a "$SYLVA" explore $X >stdout.txt 2>stderr.txt || fail "explore: $(cat stderr.txt)"
    if grep -q 'rendering with window (llvmpipe\|rendering with window (softpipe' stdout.txt; then
        grep -q '^explore: holding frames near 50 ms on a software rasteriser .*lod_scale 0.05..2)' stdout.txt ||
            fail "explore does not hold a frame time: $(cat stdout.txt)"
        xvfb-run -a "$SYLVA" explore $X --lod-scale 2 --target-ms 80 >stdout.txt 2>stderr.txt || fail "explore --lod-scale"
        grep -q '^explore: holding frames near 80 ms by .*lod_scale 0.2..8)' stdout.txt ||
            fail "explore ignores --lod-scale or --target-ms: $(cat stdout.txt)"
        xvfb-run -a "$SYLVA" explore $X --target-ms 0 >stdout.txt 2>stderr.txt || fail "explore --target-ms 0"
        grep -q 'holding frames' stdout.txt && fail "explore --target-ms 0 still holds a frame time"
        checks=$((checks + 3))
    fi
fi

# The wind at a point, as CSV.
"$SYLVA" wind --ticks 600 --csv w.csv --set terrain.resolution=129 >stdout.txt 2>stderr.txt || fail "wind: $(cat stderr.txt)"
checks=$((checks + 1))
[ "$(head -1 w.csv)" = "tick,t,phase,speed_global,dir_x,dir_z,speed_local,angle,velocity" ] || fail "wind CSV header"
checks=$((checks + 1))
[ "$(wc -l <w.csv)" -eq 601 ] || fail "wind CSV has $(wc -l <w.csv) lines, want 601"
checks=$((checks + 1))
awk -F, 'NR > 1 && ($1 != NR - 1 || ($3 != "calm" && $3 != "rising" && $3 != "falling") || $4 < 1 || $4 > 12 ||
    ($5 * $5 + $6 * $6 - 1) ^ 2 > 1e-6 || $7 < 0) { bad++ } END { exit bad > 0 }' w.csv || fail "wind CSV values"
# The same as a plot, alone or beside the CSV, with nothing half-written on a bad path.
"$SYLVA" wind --ticks 1200 --plot w.png --set terrain.resolution=129 >stdout.txt 2>stderr.txt || fail "wind --plot: $(cat stderr.txt)"
set -- $("$PNGINFO" w.png)
[ "${1:-0}" -eq 1290 ] && [ "${2:-0}" -eq 620 ] || fail "wind plot is ${1:-?}x${2:-?}, want 1290x620"
grep -q "^wrote w.png (1200 ticks" stdout.txt || fail "wind --plot said: $(cat stdout.txt)"
"$SYLVA" wind --ticks 60 --csv w2.csv --plot w2.png --set terrain.resolution=129 >stdout.txt 2>stderr.txt &&
    [ -f w2.csv ] && [ -f w2.png ] && grep -q "^wrote w2.csv and w2.png" stdout.txt || fail "wind --csv and --plot: $(cat stdout.txt stderr.txt)"
"$SYLVA" wind --ticks 60 --csv w3.csv --plot nodir/w3.png --set terrain.resolution=129 >/dev/null 2>stderr.txt
[ $? -eq 2 ] && [ ! -f w3.csv ] || fail "wind with an unwritable plot: $(cat stderr.txt)"
checks=$((checks + 3))
printf '[species.pine]\nmodel = builtin:pine\nlength = 120\ndamping = 0.95\n[species.oak]\nmodel = builtin:broadleaf\nlength = 40\n' >trees.ini
"$SYLVA" wind --scene trees.ini --species oak --ticks 3000 --csv seed.csv --at 100,200 --set wind.pendulum=seed \
    --set wind.volatility=50 --set terrain.resolution=129 >stdout.txt 2>stderr.txt || fail "wind seed: $(cat stderr.txt)"
grep -q "seed pendulum, species oak" stdout.txt || fail "wind did not use the seed pendulum of oak: $(cat stdout.txt)"
checks=$((checks + 1))
awk -F, 'NR > 1 && ($8 > 1.5708 || $8 < -1.5708) { bad++ } NR > 1 && $3 != "calm" { gusty++ }
    END { exit bad > 0 || gusty == 0 }' seed.csv || fail "seed angles out of range or no gusts"

# ---- sizes that follow from inputs (issue 13): bounded where they are
# computed, the bound an input error naming the keys; long runs say how far
# they are --------------------------------------------------------------------
expect_bad "wind.front_speed_mps = 0.1: a gust front takes 833.3 h to cross the 300000x300000 m terrain" \
    wind --ticks 10 --csv out.csv --set terrain.size_x_m=300000 --set wind.front_speed_mps=0.1 \
    --set wind.cell_m=10000 --set terrain.resolution=65
grep -q "at most 24 h; for this terrain wind.front_speed_mps must be at least 3.48" stderr.txt ||
    fail "the front bound quotes no speed: $(cat stderr.txt)"
checks=$((checks + 1))
# The longest wind run tells its progress on stderr within seconds.
timeout -s INT 12 "$SYLVA" wind --ticks 10000000 --csv long.csv --set terrain.resolution=65 >/dev/null 2>stderr.txt
grep -q '^sylva: wind: [0-9]*/10000000 ticks ([0-9.]*%), [0-9.]* s, about [0-9]* s left$' stderr.txt ||
    fail "a long wind run shows no progress: $(cat stderr.txt)"
checks=$((checks + 1))
# A frame the context cannot hold is the size's fault, with the most it can:
# made to happen on the software rasteriser by a limit on memory (where the
# build can run under one at all: a sanitizer's cannot).
printf '#!/bin/sh\nulimit -v 800000\nexec "%s" "$@"\n' "$SYLVA" >lowmem.sh
chmod +x lowmem.sh
if ./lowmem.sh --version >/dev/null 2>&1; then
    full_sylva=$SYLVA
    SYLVA=./lowmem.sh
    expect_bad "--width/--height: a 16384x16384 frame: " render --backend osmesa --set scene.plants=off \
        --set terrain.resolution=65 --width 16384 --height 16384 --out out.png
    grep -q "cannot hold it; at most about [0-9]*x[0-9]* of this shape" stderr.txt ||
        fail "the frame bound says no size: $(cat stderr.txt)"
    checks=$((checks + 1))
    SYLVA=$full_sylva
    # A few plants on a 100 km terrain: placement's memory follows the
    # plants (its spacing grid once took 3.3 GB here).
    printf '[terrain]\nsize_x_m = 100000\nresolution = 65\n[wind]\ncell_m = 1000\n[species.pine]\nmodel = builtin:pine\ndensity_per_ha = 0.0001\n' >vast.ini
    ./lowmem.sh scatter --scene vast.ini --out vast.csv >stdout.txt 2>stderr.txt || fail "scatter on 100 km: $(cat stderr.txt)"
    [ "$(wc -l <vast.csv)" -gt 50 ] || fail "scatter on 100 km placed $(wc -l <vast.csv) lines"
    checks=$((checks + 1))
fi

# ---- bad usage ---------------------------------------------------------------
expect_bad "unknown command 'frobnicate'" frobnicate
expect_bad "unknown option '--bogus'" render --bogus
expect_bad "unexpected argument 'stray'" render stray
expect_bad "--width '0'" render --width 0
expect_bad "--height 'tall'" render --height tall
expect_bad "--width" render --width
expect_bad "--camera '1,2,3': only 3 values; expected X,Y,Z,YAW,PITCH" render --camera 1,2,3
expect_bad "--camera '1,2,3,4,5,6': more than 5 values" render --camera 1,2,3,4,5,6
expect_bad "--camera '1,2,3,4,nan': value 5 of 5, 'nan', is not a number" render --camera 1,2,3,4,nan
expect_bad "--camera '1,x,3,4,5': value 2 of 5, 'x', is not a number" render --camera 1,x,3,4,5
expect_bad "--camera '1e30,2,3,4,5': value 1 of 5, '1e30', is outside -1e7..1e7" render --camera 1e30,2,3,4,5
expect_bad "pitch 95" render --camera 1,2,3,4,95
expect_bad "--out 'x.jpg'" render --out x.jpg
expect_bad "--backend 'vulkan'" render --backend vulkan
expect_bad "--lod 'some'" render --lod some
expect_bad "--frames '-1'" explore --frames -1
expect_bad "unknown option '--frames'" render --frames 3
expect_bad "no/such/dir/out.png" render --out no/such/dir/out.png

expect_bad "needs --ticks N" wind --csv w2.csv
expect_bad "--ticks '0'" wind --ticks 0 --csv w2.csv
expect_bad "--csv 'w.txt'" wind --ticks 5 --csv w.txt
expect_bad "--at 1e+06,5: outside the terrain" wind --ticks 5 --csv out.csv --at 1e6,5 --set terrain.resolution=65
expect_bad "--at 'north'" wind --ticks 5 --csv out.csv --at north
expect_bad "--species 'birch': no such species in the scene (species: pine, oak)" \
    wind --scene trees.ini --species birch --ticks 5 --csv out.csv
expect_bad "wind.volatility = '20': must be a number 50..10000" wind --ticks 5 --csv out.csv --set wind.volatility=20
expect_bad "wind.pendulum = 'wobbly': must be one of smooth|seed" render --set wind.pendulum=wobbly --out out.png
expect_bad "--set: wind.speed_min = 20 is above speed_max = 12" \
    wind --ticks 5 --csv out.csv --set wind.speed_min=20 --set terrain.resolution=65
expect_bad "unknown key 'colour' in [species.pine]" render --set species.pine.colour=red --out out.png
expect_bad "species.pine.length = '0'" render --set species.pine.length=0 --out out.png
expect_bad "species name 'a b'" render --set "species.a b.length=3" --out out.png
expect_bad "--species 'oak': not a species of the scene (pine, broadleaf, shrub, grass)" render --species oak --out out.png
expect_bad "--set: species x: unknown model 'builtin:palm' (built-in: builtin:pine" \
    render --set species.x.model=builtin:palm --species x --out out.png
expect_bad "[species.y] has no model" render --set species.y.length=40 --species y --out out.png
expect_bad "nope.obj" render --set species.z.model=nope.obj --species z --out out.png
printf 'glTF\002\000\000\000garbage' >bad.glb
expect_bad "bad.glb" render --set species.g.model=bad.glb --species g --out out.png
expect_bad "Birch_Leafs" render --scene "$DATA/birch.ini" --set species.birch.texture.Birch_Leafs=x.png \
    --species birch --out out.png

# ---- scene and model files the fuzzer found (tests/data/fuzz): long section
# names refused, not merged; a user's data/default.ini is the user's; hostile
# glTF files refused before assimp reads them ---------------------------------------
MODELS=$DATA/../tests/data/fuzz
expect_bad "ini-long-species-names-merged.ini:3: section [species.aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa...] is 69 characters long; a section name may have at most 49" \
    scatter --scene "$MODELS/ini-long-species-names-merged.ini" --out out.csv
mkdir -p edited/data
sed -e 's/^\[species\.shrub\]/[species.bush]/' -e '/^\[species\.grass\]/,$d' "$DATA/default.ini" >edited/data/default.ini
(cd edited && "$SYLVA" scatter --scene data/default.ini --set terrain.resolution=129 --out ../edited.csv) \
    >stdout.txt 2>stderr.txt || fail "scatter --scene data/default.ini (an edited copy): $(cat stderr.txt)"
checks=$((checks + 1))
species=$(awk -F, 'NR > 1 { print $1 }' edited.csv 2>/dev/null | sort -u | tr '\n' ' ')
[ "$species" = "broadleaf bush pine " ] || fail "an edited data/default.ini placed '$species', want its pine, broadleaf and bush"
expect_bad "--set: $MODELS/assimp-glb-segv-strcmp.glb: not a valid glTF file: accessors[1] has no componentType" \
    render --set species.g.model="$MODELS/assimp-glb-segv-strcmp.glb" --species g --out out.png
cp "$MODELS/assimp-glb-20bytes-malloc-4GiB.glb" tiny.glb
printf '[terrain]\nresolution = 65\n[species.tree]\nmodel = tiny.glb\n' >hostile.ini
expect_bad "hostile.ini:4: tiny.glb: the GLB header says 1008 bytes but the file has 20" scatter --scene hostile.ini --out out.csv
expect_bad "tiny.glb: the GLB header says 1008 bytes" render --scene hostile.ini --species tree --out out.png

# ---- flags: once each, outputs never over inputs, the shipped DEM as README runs it
expect_bad "--out: given twice; give it once" render --out a.png --out out.png
expect_bad "--lod: a --species sheet draws one plant" render --species builtin:pine --lod full --out out.png
cp dem16.png mine.png
expect_bad "--out 'mine.png': that is this run's input (terrain.source)" render --terrain mine.png --out mine.png
cmp -s dem16.png mine.png || fail "render --terrain mine.png --out mine.png changed its input"
"$SYLVA" render --scene "$DATA/slavnik.ini" --width 160 --height 90 --out slavnik.png >stdout.txt 2>stderr.txt ||
    fail "render --scene data/slavnik.ini: $(cat stderr.txt)"
expect_png slavnik.png 160 90 snowy

# ---- bad scene values ------------------------------------------------------------
expect_bad "--set: terrain.size_x_m = 'nan'" render --set terrain.size_x_m=nan --out out.png
expect_bad "terrain.size_z_m = '-5'" render --set terrain.size_z_m=-5 --out out.png
expect_bad "unknown key 'colour'" render --set terrain.colour=red --out out.png
expect_bad "unknown section [sky]" render --set sky.colour=red --out out.png
expect_bad "expected section.key=value" render --set nodot --out out.png
expect_bad "--seed: scene.seed = 'x'" render --seed x --out out.png
expect_bad "terrain.resolution = '1'" render --set terrain.resolution=1 --out out.png
expect_bad "bad.ini:3: terrain.height_max_m = 'lots'" render --scene bad.ini --out out.png
expect_bad "missing.ini: cannot open" render --scene missing.ini --out out.png

# ---- bad heightmaps ----------------------------------------------------------------
expect_bad "truncated.png: corrupt or truncated" render --terrain truncated.png --out out.png
expect_bad "zero.png: empty file" render --terrain zero.png --out out.png
expect_bad "corrupt.png" render --terrain corrupt.png --out out.png
expect_bad "one.png: heightmap is 1x1" render --terrain one.png --out out.png
expect_bad "wide.png: heightmap is 16385x2" render --terrain wide.png --out out.png
expect_bad "truncated.pgm: PGM data truncated" render --terrain truncated.pgm --out out.png
expect_bad "mismatch.r16: file holds 1000 samples but 30x30 needs 900" \
    render --terrain mismatch.r16 --set terrain.raw_width=30 --set terrain.raw_height=30 --out out.png
expect_bad "mismatch.r16: 1000 samples do not make a square" render --terrain mismatch.r16 --out out.png
expect_bad "nohead.asc: missing header line 'cellsize'" render --terrain nohead.asc --out out.png
expect_bad "shortrow.asc:7: row 2 has 2 values, ncols is 3" render --terrain shortrow.asc --out out.png
expect_bad "text.asc:7: 'five' is not a number" render --terrain text.asc --out out.png
expect_bad "absent.png: cannot open" render --terrain absent.png --out out.png
expect_bad "heights.tif: unknown heightmap format" render --terrain heights.tif --out out.png

# ---- heightmaps the fuzzer found (tests/data/fuzz): sizes bounded, images
# checked from their header before decoding ------------------------------------------
FUZZ=$DATA/../tests/data/fuzz
expect_bad "asc-tiny-cellsize-hang-suggest-view.asc: cellsize 1e-44 makes the terrain 1e-44 x 1e-44 m; each side must be 1..1e7 m" \
    render --terrain "$FUZZ/asc-tiny-cellsize-hang-suggest-view.asc" --out out.png
printf 'ncols 3\nnrows 3\nxllcorner 10\nyllcorner 89.9995\ncellsize 0.0001\n1 2 3\n4 5 6\n7 8 9\n' >pole.asc
expect_bad "pole.asc: cellsize 0.0001 degrees at latitude 89.9997 makes the terrain" render --terrain pole.asc --out out.png
expect_bad "png-tga-as-heightmap-6217x6168-64bytes.png: not a PNG file" \
    render --terrain "$FUZZ/png-tga-as-heightmap-6217x6168-64bytes.png" --out out.png
expect_bad "png-tga-4096x62473-decoded-before-side-check.png: not a PNG file" \
    render --terrain "$FUZZ/png-tga-4096x62473-decoded-before-side-check.png" --out out.png
expect_bad "png-4096x62473-sides-before-decoding.png: heightmap is 4096x62473; each side must be 2..16384" \
    render --terrain "$FUZZ/png-4096x62473-sides-before-decoding.png" --out out.png
expect_bad "stb-png-null-plus-zero-ub.png: corrupt PNG" render --terrain "$FUZZ/stb-png-null-plus-zero-ub.png" --out out.png

# ---- signals: an interrupted run leaves no temporary, says so, and bench
# reports the frames it measured ---------------------------------------------------
# wait_for PATTERN FILE: up to 120 s for a line in FILE, or for a file
# matching PATTERN when FILE is empty.
wait_for() {
    n=0
    while [ $n -lt 240 ]; do
        if [ -n "$2" ]; then grep -q "$1" "$2" 2>/dev/null && return 0
        else ls $1 >/dev/null 2>&1 && return 0; fi
        sleep 0.5
        n=$((n + 1))
    done
    return 1
}
rm -f sig.png sig.png.tmp.*
# A long wind warm-up keeps it busy: everything else comes from the cache.
"$SYLVA" render $T --time 86400 --out sig.png >/dev/null 2>sig.txt &
pid=$!
wait_for "sig.png.tmp.*" "" || fail "render made no temporary to interrupt"
kill -TERM $pid
wait $pid
rc=$?
[ $rc -eq 143 ] || fail "render after SIGTERM: exit $rc"
grep -qx "sylva: interrupted" sig.txt || fail "render after SIGTERM said: $(cat sig.txt)"
ls sig.png sig.png.tmp.* >/dev/null 2>&1 && fail "render after SIGTERM left: $(ls sig.png*)"
checks=$((checks + 3))
rm -f sig.json sig.json.tmp.*
"$SYLVA" bench $T --frames 100000 --json sig.json >sig.out 2>sig.txt &
pid=$!
wait_for "running median" sig.txt || fail "bench showed no progress to interrupt"
kill -INT $pid
wait $pid
rc=$?
[ $rc -eq 130 ] || fail "bench after SIGINT: exit $rc"
grep -q "interrupted; the figures above are for the [1-9][0-9]* frames measured" sig.txt ||
    fail "bench after SIGINT said: $(cat sig.txt)"
grep -q "median [0-9.]* ms" sig.out && grep -q '"interrupted": true' sig.json ||
    fail "bench after SIGINT reported: $(cat sig.out sig.json)"
checks=$((checks + 3))

echo "$checks checks, $fails failed"
[ "$fails" -eq 0 ]
