#!/bin/sh
# fuzz-seeds.sh [BIN_DIR] - regenerate the tool-made seed inputs of the
# libFuzzer harnesses (docs/fuzzing.md) with the built tools (BIN_DIR, or
# $FXD_BIN, default build/$(cc -dumpmachine)/bin): small maps of every kind
# from fxd-map gen, images and Y4M clips from fxd-map render. They go to
# tests/fuzz/seeds/fuzz_NAME/gen-*; the previous gen-* files are replaced,
# every other seed (hand-written, regress-*) is kept. Every seed stays a
# few KB: 32x24 views of 64x48 sources.
#
# fuzz_map gets the maps as they are and, for some, with the mode byte 7
# in front (fix CRCs, file size and magic: tests/fuzz/fuzz_map.c);
# fuzz_core gets them behind its 16 parameter bytes (tests/fuzz/fuzz_core.c);
# fuzz_png gets its images also behind the mode byte 1 (fix chunk CRCs).
#
# Exit status: 0 done; 1 a tool is missing or failed (the seeds are then
# partly regenerated: run it again).
set -eu
cd "$(dirname "$0")/.."
bin=${1:-${FXD_BIN:-build/$(${CC:-cc} -dumpmachine)/bin}}
map="${RUNNER:-} $bin/fxd-map"
[ -x "$bin/fxd-map" ] || { echo "fuzz-seeds: no $bin/fxd-map (build the tools first: make tools)" >&2; exit 1; }
case "$bin" in /*) ;; *) bin=$(pwd)/$bin; map="${RUNNER:-} $bin/fxd-map" ;; esac
S=tests/fuzz/seeds
tmp=$(mktemp -d "${TMPDIR:-/tmp}/fuzz-seeds.XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM

for h in map core pnm png y4m; do
  mkdir -p "$S/fuzz_$h"
  rm -f "$S/fuzz_$h"/gen-*
done

# put DIR NAME FILE: move a finished file into place (rename: atomic)
put() { cp "$3" "$tmp/put.tmp" && mv -f "$tmp/put.tmp" "$S/$1/gen-$2"; }

# ---- maps ---------------------------------------------------------------
g() { # g NAME FLAGS...: one map, for fuzz_map
  n=$1; shift
  # made in $tmp under a plain name: the provenance text records the command line
  (cd "$tmp" && $map gen --src 64x48 --out 32x24 "$@" -o "$n.fxdmap" 2>/dev/null)
  put fuzz_map "$n.fxdmap" "$tmp/$n.fxdmap"
}
g coord-f5-u16 --frac 5 --format u16
g coord-f8-u16 --frac 8 --format u16 --hfov 170
g coord-f8-u24 --frac 8 --format u24 --chroma jpeg
g coord-f6-u24-mpeg2 --frac 6 --format u24 --chroma mpeg2 --hfov 150 --out 24x16
g weights-f5 --kind weights --frac 5 --hfov 170 --out 16x12
g weights-f7-paldv --kind weights --frac 7 --chroma paldv --out 16x12
g mesh-s16 --kind mesh --mesh-step 3 --hfov 170
g mesh-s24-jpeg --kind mesh --mesh-step 2 --format s24 --chroma jpeg --hfov 160
g mesh-s6-mpeg2 --kind mesh --mesh-step 6 --chroma mpeg2
# a cropped image circle: panorama rows leave and re-enter the frame (rows of several spans)
g mesh-pano --kind mesh --mesh-step 2 --view panorama --mount ceiling --fov 200 --radius 36
g mesh-pano-jpeg --kind mesh --mesh-step 3 --view panorama --mount ceiling --fov 200 --radius 36 --chroma jpeg
g coord-quad --frac 7 --out 24x16 --quad --mount ceiling --tilt -30 --chroma jpeg
g mesh-equirect --kind mesh --mesh-step 2 --view equirect --lon -150,150 --lat -80,80
(cd "$tmp" && $map gen --src 8x6 --out 4x3 -o tiny.fxdmap 2>/dev/null)
put fuzz_map tiny.fxdmap "$tmp/tiny.fxdmap"
(cd "$tmp" && $map gen --src 8x6 --out 3x3 --kind mesh --mesh-step 2 --chroma jpeg -o tiny-mesh.fxdmap 2>/dev/null)
put fuzz_map tiny-mesh.fxdmap "$tmp/tiny-mesh.fxdmap"
# A tile plan, where this fxd-map has one.
if $map gen --help 2>&1 | grep -q -- '--tile-plan'; then
  g coord-tiles --frac 8 --tile-plan 16x8 --chroma jpeg --hfov 170
  g mesh-tiles --kind mesh --mesh-step 3 --tile-plan 8x8 --hfov 170
fi

# fuzz_map with the mode byte: CRCs, size and magic fixed before opening
for n in coord-f5-u16 weights-f7-paldv mesh-s24-jpeg tiny-mesh; do
  { printf '\007'; cat "$tmp/$n.fxdmap"; } > "$tmp/fix.bin"
  put fuzz_map "fix-$n.bin" "$tmp/fix.bin"
done

# fuzz_core: 16 parameter bytes (fuzz_core.c: fixes, format, paddings,
# band, plane_u8 channels and flags and band, fill, pixel seed), then a map
core() { # core NAME MAP PARAMS(octal escapes)
  { printf "$3"; cat "$tmp/$2.fxdmap"; } > "$tmp/core.bin"
  put fuzz_core "$1.bin" "$tmp/core.bin"
}
core gray-coord-f5 coord-f5-u16 '\000\000\000\000\000\000\377\377\000\000\000\000\001\002\003\004'
core rgb-coord-u16-pad coord-f8-u16 '\000\001\012\023\003\000\011\000\021\002\005\007\005\006\007\010'
core i420-coord-u24 coord-f8-u24 '\000\004\022\051\000\000\377\377\012\003\000\200\011\012\013\014'
core nv12-coord-mpeg2 coord-f6-u24-mpeg2 '\000\003\001\001\005\000\007\000\036\000\000\020\015\016\017\020'
core rgba-weights weights-f5 '\000\002\007\000\000\000\377\377\003\000\000\001\021\022\023\024'
core i420-weights-paldv weights-f7-paldv '\000\004\000\000\000\000\377\377\010\000\000\000\025\026\027\030'
core gray-mesh mesh-s16 '\000\000\003\005\002\000\010\000\001\004\000\000\031\032\033\034'
core nv12-mesh-s24 mesh-s24-jpeg '\000\003\054\011\000\000\377\377\016\000\000\040\035\036\037\040'
core i420-mesh-s6 mesh-s6-mpeg2 '\000\004\000\000\001\000\002\000\030\000\000\000\041\042\043\044'
core rgb-mesh-pano mesh-pano '\000\001\000\007\000\000\377\377\002\000\000\000\045\046\047\050'
core nv12-quad coord-quad '\000\003\000\000\000\000\377\377\024\000\000\000\051\052\053\054'
core gray-tiny tiny '\000\000\001\001\000\000\001\000\000\000\000\000\055\056\057\060'
core i420-tiny-mesh tiny-mesh '\000\004\077\077\001\000\001\000\016\000\000\000\061\062\063\064'
if [ -f "$tmp/coord-tiles.fxdmap" ]; then
  core i420-tiles coord-tiles '\000\004\000\000\000\000\377\377\010\000\000\000\065\066\067\070'
  core gray-mesh-tiles mesh-tiles '\000\000\000\000\000\000\377\377\010\000\000\000\071\072\073\074'
fi

# ---- images and clips -----------------------------------------------------
r() { $map render --src 32x24 --fov 180 --ss 1 "$@" 2>/dev/null; }
r -o "$tmp/rgb.ppm" && put fuzz_pnm rgb.ppm "$tmp/rgb.ppm"
r --gray -o "$tmp/gray.pgm" && put fuzz_pnm gray.pgm "$tmp/gray.pgm"
if $map render --help 2>&1 | grep -q 'png (if built with libpng)' && r -o "$tmp/rgb.png" 2>/dev/null; then
  put fuzz_png rgb.png "$tmp/rgb.png"
  r --gray --mount ceiling -o "$tmp/gray.png" && put fuzz_png gray.png "$tmp/gray.png"
  # with the mode byte 1: chunk CRCs recomputed before decoding (fuzz_png.c)
  for n in rgb gray; do
    { printf '\001'; cat "$tmp/$n.png"; } > "$tmp/fix.bin"
    put fuzz_png "fix-$n.bin" "$tmp/fix.bin"
  done
fi
for c in jpeg mpeg2 paldv mono; do
  $map render --src 16x12 --fov 180 --ss 1 --y4m "$tmp/$c.y4m" --frames 2 --chroma "$c" 2>/dev/null
  put fuzz_y4m "$c.y4m" "$tmp/$c.y4m"
done
echo "fuzz-seeds: $(ls $S/fuzz_*/gen-* | wc -l | tr -d ' ') seeds in $S/fuzz_{map,core,pnm,png,y4m}"
