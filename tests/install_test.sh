#!/bin/sh
# sylva as users get it: `cmake --install` into a prefix (staged, then moved,
# so nothing may remember where it was made), the exported names of
# libsylva.so, then examples/ built against the prefix four ways and every
# program run: CMake with sylva::sylva and with sylva::sylva_static, and cc
# with `pkg-config --cflags --libs sylva`, shared and --static.
# Last, the picture of examples/own_context (the program's own context and
# camera, sylva drawing into it) against `sylva render` of the same view.
# usage: install_test.sh BUILD_DIR SOURCE_DIR LIBDIR CMAKE CC PNGDIFF
set -u
BUILD=$1
SRC=$2
LIBDIR=$3
CMAKE=$4
CC=$5
PNGDIFF=$6
work=$BUILD/install-test
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work" && mkdir -p "$work" || exit 1
# The generated terrain is cached here, not in the user's home.
export XDG_CACHE_HOME="$work/cache"
log=$work/log.txt

# -- install, then move the prefix ------------------------------------------
"$CMAKE" --install "$BUILD" --prefix "$work/staged" >"$log" 2>&1 || { cat "$log"; fail "cmake --install"; }
mv "$work/staged" "$work/prefix" || exit 1
prefix=$work/prefix
lib=$prefix/$LIBDIR
for f in include/sylva/sylva.h include/sylva/core.h include/sylva/terrain.h include/sylva/wind.h \
         include/sylva/vegetation.h include/sylva/scene.h include/sylva/render.h \
         "$LIBDIR/libsylva.a" "$LIBDIR/libsylva.so" "$LIBDIR/libsylva.so.0" \
         "$LIBDIR/cmake/sylva/sylvaConfig.cmake" "$LIBDIR/cmake/sylva/sylvaConfigVersion.cmake" \
         "$LIBDIR/pkgconfig/sylva.pc" bin/sylva; do
    [ -e "$prefix/$f" ] || fail "not installed: $f"
done
if grep -rn '#include "[a-z]*/' "$prefix/include/sylva" >/dev/null; then
    fail "an installed header includes by a source path"
fi
for h in "$prefix"/include/sylva/*.h; do # each one on its own, as C11
    echo "#include <sylva/${h##*/}>" | "$CC" -std=c11 -Wall -Wextra -pedantic -Werror -fsyntax-only \
        -I"$prefix/include" -x c - || fail "include/sylva/${h##*/} does not compile on its own"
done

# -- what libsylva.so exports: public names only, and no stb ----------------
if command -v nm >/dev/null 2>&1; then
    nm -D --defined-only "$lib/libsylva.so" | awk '{print $NF}' >"$work/exports.txt" || fail "nm"
    grep -q '^sy_image_load$' "$work/exports.txt" || fail "libsylva.so does not export sy_image_load"
    grep -q '^scene_default_ini$' "$work/exports.txt" || fail "libsylva.so does not export scene_default_ini"
    grep -q '^sylva_version$' "$work/exports.txt" || fail "libsylva.so does not export sylva_version"
    other=$(grep -v -E '^(sy|terrain|wind|veg|scene|render|sylva)_' "$work/exports.txt")
    [ -z "$other" ] || fail "libsylva.so exports private names: $(echo $other | head -c 400)"
    nm "$lib/libsylva.a" 2>/dev/null | grep -E ' [TDBR] (stbi|stb_|stbiw)' && fail "libsylva.a defines stb names"
    readelf -d "$lib/libsylva.so" | grep -q 'NEEDED.*libstb' && fail "libsylva.so links libstb"
fi

# -- each program of examples/, run with no arguments -------------------------
run() { # run NAME PROGRAM
    (cd "$work" && "$2") </dev/null >"$work/run.txt" 2>&1
    rc=$?
    if [ "$rc" -eq 77 ]; then
        echo "  $1: skipped (77): $(tail -n 1 "$work/run.txt")"
    elif [ "$rc" -ne 0 ]; then
        cat "$work/run.txt"
        fail "$1 exited $rc"
    else
        echo "  $1: ok"
    fi
}

for link in sylva::sylva sylva::sylva_static; do
    b=$work/cmake-${link#sylva::}
    echo "CMake, $link:"
    "$CMAKE" -S "$SRC/examples" -B "$b" -DCMAKE_PREFIX_PATH="$prefix" -DSYLVA_LINK="$link" \
        -DCMAKE_C_COMPILER="$CC" -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_FLAGS=-Werror >"$log" 2>&1 ||
        { cat "$log"; fail "configuring examples/ with $link"; }
    "$CMAKE" --build "$b" >"$log" 2>&1 || { cat "$log"; fail "building examples/ with $link"; }
    [ -s "$b/examples.txt" ] || fail "examples/ lists no program"
    while read -r name pkgs; do
        if [ "$link" = sylva::sylva_static ]; then
            readelf -d "$b/$name" | grep -q 'NEEDED.*libsylva' && fail "$name ($link) needs libsylva.so"
        else
            readelf -d "$b/$name" | grep -q 'NEEDED.*libsylva\.so\.0' || fail "$name ($link) does not need libsylva.so.0"
        fi
        run "$name" "$b/$name"
    done <"$b/examples.txt"
done

export PKG_CONFIG_PATH="$lib/pkgconfig${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}"
command -v pkg-config >/dev/null 2>&1 || fail "pkg-config not installed"
[ "$(pkg-config --modversion sylva)" = "$(sed -n 's/^Version: //p' "$lib/pkgconfig/sylva.pc")" ] || fail "pkg-config --modversion"
flags="-std=c11 -Wall -Wextra -pedantic -Werror"
b=$work/pkg-config
mkdir -p "$b"
while read -r name pkgs; do
    echo "pkg-config, $name:"
    # shellcheck disable=SC2086
    "$CC" $flags -o "$b/$name" "$SRC/examples/$name.c" $(pkg-config --cflags --libs sylva $pkgs) -lm \
        -Wl,-rpath,"$lib" >"$log" 2>&1 || { cat "$log"; fail "cc $name.c \$(pkg-config --cflags --libs sylva $pkgs)"; }
    readelf -d "$b/$name" | grep -q 'NEEDED.*libsylva\.so\.0' || fail "$name does not need libsylva.so.0"
    run "$name (shared)" "$b/$name"
    # The linker takes libsylva.so when both are there: ask for the archive.
    static_libs=$(pkg-config --static --libs sylva $pkgs | sed 's/-lsylva\( \|$\)/-l:libsylva.a\1/')
    # shellcheck disable=SC2086
    "$CC" $flags -o "$b/$name-static" "$SRC/examples/$name.c" $(pkg-config --cflags sylva $pkgs) $static_libs -lm \
        >"$log" 2>&1 || { cat "$log"; fail "cc $name.c \$(pkg-config --static --libs sylva $pkgs)"; }
    readelf -d "$b/$name-static" | grep -q 'NEEDED.*libsylva' && fail "$name-static needs libsylva.so"
    run "$name (static)" "$b/$name-static"
done <"$work/cmake-sylva/examples.txt"
# -- a host's context and camera draw what sylva draws ----------------------
# The same default scene, view, sun and size; the two differ only in their
# near planes (and so in depth precision where plants meet the ground).
oc=$work/cmake-sylva/own_context
if [ -x "$oc" ]; then
    (cd "$work" && "$oc" --no-cube --width 320 --height 180 --out own.png) >"$log" 2>&1
    rc=$?
    if [ "$rc" -eq 77 ]; then
        echo "own_context against sylva render: skipped (no EGL here)"
    else
        [ "$rc" -eq 0 ] || { cat "$log"; fail "own_context --no-cube"; }
        (cd "$work" && "$prefix/bin/sylva" render --backend egl --width 320 --height 180 --out sylva.png) >"$log" 2>&1 ||
            { cat "$log"; fail "sylva render"; }
        mad=$("$PNGDIFF" "$work/own.png" "$work/sylva.png" 2.0) || fail "own_context differs from sylva render by $mad/255"
        echo "own_context against sylva render: $mad/255"
    fi
fi
echo "install test passed"
