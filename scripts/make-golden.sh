#!/bin/sh
# make-golden.sh - regenerate the golden vectors in maps/golden/ (see
# docs/golden.md): the committed maps, the rendered scene, the digests the
# core must reproduce on every target, and maps/golden/README.md.
#
# Run from the repository root on a HOST, through `make golden`, which sets
#   FXD_BIN          the directory of the host fxd-map and fxd-apply
#   FXD_TEST_GOLDEN  the host build of tests/test_golden
# Maps and the scene come from libm and are not bit-stable across machines:
# regenerate them only when the map format or the core's arithmetic changes
# on purpose, never on a target, and review the diff of digests.txt. A run
# that fails part way leaves maps/golden incomplete: restore it from git.
set -eu
cd "$(dirname "$0")/.."
bin=${FXD_BIN:?FXD_BIN must name the tools directory}
tg=${FXD_TEST_GOLDEN:?FXD_TEST_GOLDEN must name the test_golden binary}
run() { "$@"; } # host tools only: no RUNNER, maps are never made on a target
out=maps/golden
tmp=$(mktemp -d "${TMPDIR:-/tmp}/fxd-golden.XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM
mkdir -p "$out"
rm -f "$out"/*.fxdmap "$out"/scene.ppm "$out"/digests.txt

# README rows, filled as the files are made
: > "$tmp/files.md"
: > "$tmp/commands.txt"
note() { # FILE DESCRIPTION
  printf '| `%s` | %s | %s |\n' "$1" "$(wc -c < "$out/$1" | tr -d ' ')" "$2" >> "$tmp/files.md"
}
cmd() { # record and run a tool command (paths relative to the repository root)
  echo "$*" >> "$tmp/commands.txt"
  tool=$1; shift
  run "$bin/$tool" "$@"
}

# ---- The scene: the built-in test room through the lens of the first maps
cmd fxd-map render -o $out/scene.ppm --src 96x72 --proj equidistant --fov 160 --radius 40 --ss 4
note scene.ppm "input: the test room rendered through a 160-degree equidistant lens (96x72 RGB24 PPM)"

# ---- The lens maps. Every pair differs only in its chroma section; all
# views are wider than the lens fits, so every map has invalid regions.
# Output widths 35, 40, 37, 27, 23 (and 67, 63 for meshes) leave different
# tails after 4, 8, 16 and 32 pixel vector blocks.
gen() { # NAME DESCRIPTION FXD-MAP-GEN-ARGS...
  name=$1 desc=$2; shift 2
  cmd fxd-map gen -o $out/$name "$@"
  note "$name" "$desc"
}
L1="--src 96x72 --proj equidistant --fov 160 --radius 40"
L2="--src 96x72 --proj equisolid --fov 170 --radius 44 --center 49.25,34.5"
L3="--src 300x225 --proj stereographic --fov 160 --radius 125"
L4="--src 96x72 --proj orthographic --fov 170 --radius 40"
L5="--src 96x72 --proj equidistant --fov 160 --radius 40 --center 46.5,36.75"
gen coord-u16-f5.fxdmap "coord, u16 entries, F=5, no chroma; 35x25 from 96x72" \
    $L1 --out 35x25 --hfov 160 --kind coord --frac 5 --format u16
gen coord-u16-f5-jpeg.fxdmap "the same with a C420jpeg (centre) chroma section" \
    $L1 --out 35x25 --hfov 160 --kind coord --frac 5 --format u16 --chroma jpeg
gen coord-u16-f8.fxdmap "coord, u16 entries, F=8, no chroma; 40x22 from 96x72, lens off-centre" \
    $L2 --out 40x22 --hfov 160 --kind coord --frac 8 --format u16
gen coord-u16-f8-mpeg2.fxdmap "the same with a C420mpeg2 (left) chroma section" \
    $L2 --out 40x22 --hfov 160 --kind coord --frac 8 --format u16 --chroma mpeg2
gen coord-u24-f8.fxdmap "coord, u24 entries, F=8, no chroma; 37x21 from 300x225 (x up to 299*256 > 0xFFFF)" \
    $L3 --out 37x21 --hfov 160 --kind coord --frac 8 --format u24
gen coord-u24-f8-paldv.fxdmap "the same with a C420paldv (top-left) chroma section" \
    $L3 --out 37x21 --hfov 160 --kind coord --frac 8 --format u24 --chroma paldv
gen weights-f5.fxdmap "stored weights, F=5 (n=10), no chroma; 27x19 from 96x72" \
    $L4 --out 27x19 --hfov 150 --kind weights --frac 5
gen weights-f5-paldv.fxdmap "the same with a C420paldv (top-left) chroma section" \
    $L4 --out 27x19 --hfov 150 --kind weights --frac 5 --chroma paldv
gen weights-f7.fxdmap "stored weights, F=7 (n=14), no chroma; 23x17 from 96x72, lens off-centre" \
    $L5 --out 23x17 --hfov 160 --kind weights --frac 7
gen weights-f7-mpeg2.fxdmap "the same with a C420mpeg2 (left) chroma section" \
    $L5 --out 23x17 --hfov 160 --kind weights --frac 7 --chroma mpeg2

# Mesh maps (format v1.1): the core interpolates the vertices. s and F are
# chosen for the three cases of the interpolation's rounding split
# (mesh.h: h = min(2s, 15 - F), r = 2s - h): r = 0, 1 and 2.
gen mesh-s16-f6.fxdmap "mesh, s16 vertices, F=6, s=2 (4-px grid, r=0), no chroma; 35x25 from 96x72" \
    $L1 --out 35x25 --hfov 160 --kind mesh --frac 6 --mesh-step 2 --format s16
gen mesh-s16-f6-jpeg.fxdmap "the same with a C420jpeg (centre) chroma section" \
    $L1 --out 35x25 --hfov 160 --kind mesh --frac 6 --mesh-step 2 --format s16 --chroma jpeg
gen mesh-s24-f8-mpeg2.fxdmap "mesh, s24 vertices, F=8, s=4 (16-px grid, r=1), C420mpeg2; 67x45 from 300x225" \
    $L3 --out 67x45 --hfov 160 --kind mesh --frac 8 --mesh-step 4 --format s24 --chroma mpeg2
gen mesh-s16-f7-paldv.fxdmap "mesh, s16 vertices, F=7, s=5 (32-px grid, r=2), C420paldv; 63x47 from 96x72, lens off-centre" \
    $L2 --out 63x47 --hfov 150 --kind mesh --frac 7 --mesh-step 5 --format s16 --chroma paldv

# Tile plans (docs/mapfile.md, "Tile plans"): maps with a plan are also
# remapped tile by tile, each tile from a buffer of its source rectangle,
# and must give the same digests. Edge tiles are smaller (35 = 4 x 8 + 3).
gen coord-u16-f5-jpeg-tiles.fxdmap "coord u16, F=5, C420jpeg, with a tile plan of 8x6 output tiles (4x3 chroma)" \
    $L1 --out 35x25 --hfov 160 --kind coord --frac 5 --format u16 --chroma jpeg --tile-plan 8x6
gen weights-f7-tiles.fxdmap "stored weights, F=7, no chroma, with a tile plan of 5x3 output tiles" \
    $L5 --out 23x17 --hfov 160 --kind weights --frac 7 --tile-plan 5x3
gen mesh-s24-f8-mpeg2-tiles.fxdmap "mesh, s24 vertices, F=8, s=4, C420mpeg2, with a tile plan of 16x8 output tiles" \
    $L3 --out 67x45 --hfov 160 --kind mesh --frac 8 --mesh-step 4 --format s24 --chroma mpeg2 --tile-plan 16x8

# Packed 4:2:2 (YUYV, UYVY; docs/mapfile.md, "4:2:2 chroma"): a plane 2
# chroma section of ceil(W/2) x H entries. Odd output widths (41, 27, 67)
# end rows on an unpaired Y; dense kinds and both vertex formats.
gen coord-u16-f8-422.fxdmap "coord, u16 entries, F=8, 4:2:2 chroma (plane 2); 41x22 from 96x72, lens off-centre" \
    $L2 --out 41x22 --hfov 160 --kind coord --frac 8 --format u16 --chroma 422
gen coord-u24-f8-422.fxdmap "coord, u24 entries, F=8, 4:2:2 chroma; 38x21 from 300x225" \
    $L3 --out 38x21 --hfov 160 --kind coord --frac 8 --format u24 --chroma 422
gen weights-f5-422.fxdmap "stored weights, F=5 (n=10), 4:2:2 chroma; 27x19 from 96x72" \
    $L4 --out 27x19 --hfov 150 --kind weights --frac 5 --chroma 422
gen mesh-s16-f6-422.fxdmap "mesh, s16 vertices, F=6, s=2, 4:2:2 chroma; 36x25 from 96x72" \
    $L1 --out 36x25 --hfov 160 --kind mesh --frac 6 --mesh-step 2 --format s16 --chroma 422
gen mesh-s24-f8-422.fxdmap "mesh, s24 vertices, F=8, s=4, 4:2:2 chroma; 67x45 from 300x225" \
    $L3 --out 67x45 --hfov 160 --kind mesh --frac 8 --mesh-step 4 --format s24 --chroma 422

# ---- The worked example of docs/mapfile.md, from its hex dump (which
# tests/test_mapfile.c checks against the writer)
awk 'function h(c) { return index("0123456789ABCDEF", toupper(c)) - 1 }
     /<!-- example-begin -->/ { on = 1; next }
     /<!-- example-end -->/ { on = 0 }
     on && $1 ~ /^[0-9A-Fa-f]+:$/ {
       for (i = 2; i <= 17 && $i ~ /^[0-9A-Fa-f][0-9A-Fa-f]$/; i++)
         printf "\\%03o", h(substr($i, 1, 1)) * 16 + h(substr($i, 2, 1))
     }' docs/mapfile.md > "$tmp/example.oct"
# shellcheck disable=SC2059 # the format is the byte string
printf "$(cat "$tmp/example.oct")" > $out/example-2x2.fxdmap
echo "(the hex dump between <!-- example-begin --> and <!-- example-end --> in docs/mapfile.md) > $out/example-2x2.fxdmap" >> "$tmp/commands.txt"
run "$bin/fxd-map" info $out/example-2x2.fxdmap > /dev/null
note example-2x2.fxdmap "the worked example of docs/mapfile.md: 2x2 from 4x3, coord u16, F=5, one invalid pixel"

# ---- The digests, computed by the host core (scalar kernel)
FXD_GOLDEN_DUMP="$tmp/dump" run "$tg" --write $out/digests.txt
echo "$tg --write $out/digests.txt   (the host build of tests/test_golden.c)" >> "$tmp/commands.txt"

# ---- Cross-check: fxd-apply on the scene and on a Y4M of its I420 frame
# must give the bytes the test harness digested (the harness and the tool
# agree on packing, fill and plane order).
fill=90,195,60,129
checked=0
for m in "$out"/*.fxdmap; do
  n=$(basename "$m" .fxdmap)
  for kind in ppm:rgb24 y4m:i420 yuyv:yuyv uyvy:uyvy; do
    ext=${kind%%:*} fmt=${kind#*:}
    in="$tmp/dump/in-$n.scene.$ext" want="$tmp/dump/out-$n.scene.$fmt.raw"
    [ -e "$in" ] || continue
    raw=
    case $ext in yuyv|uyvy) raw="--src-format $ext" ;; esac # raw packed 4:2:2 frames
    # shellcheck disable=SC2086 # $raw is empty or two words
    run "$bin/fxd-apply" -q -m "$m" -i "$in" $raw --fill $fill -o "$tmp/x.$ext"
    tail -c "$(wc -c < "$want")" "$tmp/x.$ext" | cmp -s - "$want" ||
      { echo "make-golden: fxd-apply disagrees with test_golden on $n $fmt" >&2; exit 1; }
    checked=$((checked + 1))
  done
done
echo "make-golden: fxd-apply agrees with the harness on $checked scene outputs"

# ---- README
{
  cat <<'EOF'
# Golden vectors

Written by `scripts/make-golden.sh` (`make golden`); do not edit. What the
vectors claim, how `tests/test_golden.c` uses them and when to regenerate
them: [docs/golden.md](../../docs/golden.md).

These maps are committed and never regenerated on a target: map generation
uses libm, whose last bits differ between machines. The claim is about the
integer core only: given these map bytes and these inputs, it produces the
bytes recorded in `digests.txt` on x86-64, aarch64 and armv7, with every
kernel (scalar and SIMD).

## Files

| file | bytes | what it is |
|---|---:|---|
EOF
  cat "$tmp/files.md"
  printf '| `digests.txt` | %s | map, input and output digests (CRC-32 and 64-bit FNV-1a) |\n' \
    "$(wc -c < $out/digests.txt | tr -d ' ')"
  cat <<'EOF'

Every output is computed with the fill value 90, 195, 60, 129 (gray: 90;
RGB: 90, 195, 60; RGBA: 90, 195, 60, 129; NV12/I420/YUYV/UYVY: Y 90, U 195,
V 60), so invalid pixels are visible in the digests. With an odd output
width, a packed 4:2:2 row's unpaired last Y (left as it was by the core)
holds the fill Y, as `fxd-apply --src-format` writes it. The inputs (the scene converted
to each pixel format, and the xorshift32 noise) are made by integer code in
`tests/test_golden.c`, as docs/golden.md specifies.

## Commands

Run from the repository root with the host tools (`build/<host>/bin`);
this is exactly what the script ran:

```
EOF
  cat "$tmp/commands.txt"
  cat <<'EOF'
```

`fxd-map info maps/golden/NAME.fxdmap` prints each map's sections and
provenance text (which repeats its command line).
EOF
} > $out/README.md.tmp
mv $out/README.md.tmp $out/README.md
echo "make-golden: wrote $(ls $out | wc -l | tr -d ' ') files in $out ($(cat $out/* | wc -c | tr -d ' ') bytes)"
