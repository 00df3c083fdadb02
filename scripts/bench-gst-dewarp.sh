#!/bin/sh
# bench-gst-dewarp.sh - the 360-degree panorama of a ceiling-mounted
# 180-degree fisheye in RGBA, 1920x1920 -> 3016x960, through GStreamer's
# OpenCV `dewarp` element and through fxdewarp (fxd-bench's case P360), on
# one CPU, in one run; prints ms a frame for both and their ratio.
# `make bench-gst` runs it.
#
# How it measures
#   GStreamer: videotestsrc makes one 1920x1920 RGBA frame, imagefreeze
#   pushes it N times, dewarp turns each into the panorama, fakesink drops
#   it (sync=false: as fast as the pipeline goes). A frame's time is the
#   wall time of gst-launch-1.0 for N2 frames minus its time for N1 frames,
#   over N2 - N1: the start-up (plugin loading, caps, the element's float
#   map) cancels. The same difference for the pipeline without dewarp (the
#   source's, imagefreeze's and the sink's own per-frame work) is
#   subtracted. The four pipelines run ROUNDS times, interleaved, and each
#   one's median wall time is used. What remains is the element's whole
#   per-frame cost: its output buffer, the cv::Mat wrapping and cv::remap
#   with the float (CV_32FC1) maps it keeps, converted by OpenCV block by
#   block on every frame.
#   fxdewarp: fxd-bench --case P360 on the same frame size and output
#   size, RGBA, the coordinate (F5, F8), stored-weights (F7) and mesh (F8)
#   maps, every kernel, one thread, interleaved frame by frame with
#   cv::remap on CV_16SC2 maps of the exact positions: the remap alone
#   (median of FRAMES frames). The ratio is GStreamer's time over the
#   fastest kernel's.
#   Everything runs under taskset -c CPU: the dewarp element ignores
#   OpenCV's thread settings (cv::remap's parallel_for_ would take every
#   core), and fxd-bench runs 1 thread.
#
# Geometry: dewarp's panorama is the polar unwrap r = y / H * (R2 - R1) +
# R1, theta = x / W * 360 deg about (x-center * W_in, y-center * H_in),
# with R = radius * W_in, and its output W x H = round-up-8(2 pi (R1 +
# R2) / 2) x round-up-8(R2 - R1): outer-radius 0.5 and inner-radius 0 on
# a 1920-wide frame give R2 = 960 and 3016x960. The centre is 959.5/1920
# (fxdewarp's pixel-centre convention; an equidistant 180-degree lens,
# elevation linear in the radius, so fxd-map gen --vmap angle). The two
# maps are the same unwrap up to the start azimuth and the direction of
# the rows (dewarp: the circle's centre on the top row; P360: on the
# bottom row), which changes the order of the reads, not their number.
#
#   FXD_BIN     the tools (default build/<cc -dumpmachine>/bin)
#   CPU         the CPU to pin to (default 1)
#   N1, N2      frame counts of the two GStreamer runs (default 10, 110)
#   ROUNDS      rounds of the four GStreamer pipelines (default 3)
#   FRAMES      fxd-bench's timed frames (default 50)
#
# Exit codes: 0 done; 2 a tool or the dewarp element is missing (the
# apt-get line is printed); 1 a run failed.
set -eu

cpu=${CPU:-1}
n1=${N1:-10}
n2=${N2:-110}
rounds=${ROUNDS:-3}
frames=${FRAMES:-50}
bin=${FXD_BIN:-build/$(${CC:-cc} -dumpmachine 2>/dev/null || echo unknown)/bin}
apt="apt-get install gstreamer1.0-opencv gstreamer1.0-tools gstreamer1.0-plugins-base gstreamer1.0-plugins-good"
me=bench-gst-dewarp.sh

for t in gst-launch-1.0 gst-inspect-1.0; do
  command -v "$t" >/dev/null 2>&1 || {
    echo "$me: $t is missing; on Debian (as root): $apt" >&2; exit 2; }
done
command -v taskset >/dev/null 2>&1 || {
  echo "$me: taskset is missing; on Debian (as root): apt-get install util-linux" >&2; exit 2; }
for e in dewarp imagefreeze videotestsrc fakesink; do
  gst-inspect-1.0 "$e" >/dev/null 2>&1 || {
    echo "$me: GStreamer element '$e' is missing (dewarp: GStreamer's OpenCV plugins);" \
         "on Debian (as root): $apt" >&2; exit 2; }
done
[ -x "$bin/fxd-bench" ] || {
  echo "$me: $bin/fxd-bench is missing: run make tools (or set FXD_BIN)" >&2; exit 2; }

src="videotestsrc num-buffers=1 pattern=smpte ! video/x-raw,format=RGBA,width=1920,height=1920,framerate=30/1"
dw="dewarp x-center=0.49973958333333 y-center=0.49973958333333 inner-radius=0 outer-radius=0.5 interpolation-method=bilinear display-mode=single-panorama ! video/x-raw,width=3016,height=960"

# Wall seconds of one pipeline: N frames, with (1) or without (0) dewarp.
run() {
  if [ "$2" = 1 ]; then mid="! $dw"; else mid=""; fi
  t0=$(date +%s.%N)
  # shellcheck disable=SC2086 # the pipeline is a list of words
  taskset -c "$cpu" gst-launch-1.0 -q $src ! imagefreeze num-buffers="$1" $mid \
    ! fakesink sync=false >/dev/null || { echo "$me: gst-launch-1.0 failed" >&2; exit 1; }
  t1=$(date +%s.%N)
  echo "$t0 $t1" | awk '{ printf "%.6f\n", $2 - $1 }'
}

median() { sort -n | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
echo "$me: GStreamer $(gst-launch-1.0 --version | sed -n 's/.*version //p' | head -n 1)," \
     "dewarp from $(gst-inspect-1.0 dewarp | sed -n 's/^ *Filename *//p'), CPU $cpu"
echo "  $rounds rounds of: dewarp x $n1 and x $n2 frames, no dewarp x $n1 and x $n2 frames"
r=0
while [ "$r" -lt "$rounds" ]; do
  run "$n1" 1 >>"$tmp/d1"
  run "$n2" 1 >>"$tmp/d2"
  run "$n1" 0 >>"$tmp/b1"
  run "$n2" 0 >>"$tmp/b2"
  r=$((r + 1))
done
d1=$(median <"$tmp/d1"); d2=$(median <"$tmp/d2")
b1=$(median <"$tmp/b1"); b2=$(median <"$tmp/b2")
gst_ms=$(echo "$d1 $d2 $b1 $b2 $n1 $n2" |
  awk '{ printf "%.3f", ((($2 - $1) - ($4 - $3)) / ($6 - $5)) * 1000 }')
base_ms=$(echo "$b1 $b2 $n1 $n2" | awk '{ printf "%.3f", (($2 - $1) / ($4 - $3)) * 1000 }')
echo "  medians (s): dewarp $d1 / $d2, without $b1 / $b2"

echo "$me: fxd-bench --case P360, RGBA, 1 thread, $frames frames, CPU $cpu"
taskset -c "$cpu" "$bin/fxd-bench" --case P360 \
  --only rgba-coord-F5,rgba-coord-F8,rgba-weights-F7,rgba-mesh-F8 --threads 1 \
  --frames "$frames" --warmup 5 --no-accuracy >"$tmp/fxd.txt" ||
  { cat "$tmp/fxd.txt"; echo "$me: fxd-bench failed" >&2; exit 1; }
grep -E '^(setting|rgba-)' "$tmp/fxd.txt" | cut -c1-96

echo
echo "RGBA 1920x1920 -> 3016x960 360-degree panorama, one CPU (ms a frame):"
printf "  %-44s %8.3f   (the pipeline without it: %.3f)\n" \
  "GStreamer dewarp (cv::remap, float maps)" "$gst_ms" "$base_ms"
awk -v g="$gst_ms" '
  $1 ~ /^rgba-/ && $3 == 1 {
    if ($2 ~ /^cv-linear/) { if (!($1 in cv)) cv[$1] = $4; next }
    if ($2 ~ /^cv-/) next
    if (!($1 in best) || $4 < best[$1]) { best[$1] = $4; impl[$1] = $2 }
  }
  END {
    n = split("rgba-coord-F5 rgba-coord-F8 rgba-weights-F7 rgba-mesh-F8", order, " ")
    for (i = 1; i <= n; i++) {
      s = order[i]
      if (s in best)
        printf "  %-44s %8.3f   dewarp / fxdewarp = %.2f\n", "fxdewarp " s " (" impl[s] ")",
               best[s], g / best[s]
    }
    if ("rgba-coord-F8" in cv)
      printf "  %-44s %8.3f   dewarp / cv::remap = %.2f\n",
             "cv::remap CV_16SC2 in fxd-bench (same run)", cv["rgba-coord-F8"],
             g / cv["rgba-coord-F8"]
  }' "$tmp/fxd.txt"
