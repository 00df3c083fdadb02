#!/bin/sh
# soak.sh - push many frames through fxd-apply's Y4M stream path and check
# that its memory use stays flat. Not a test (no time limit, minutes of
# CPU); `make soak` runs it on the host build.
usage() {
  cat <<'EOF'
Usage: scripts/soak.sh [-h]

Pushes SOAK_FRAMES Y4M frames (default 100000; SOAK_SIZE default 320x240,
SOAK_CHROMA jpeg or mono, default jpeg) through `fxd-apply -m MAP` from a
FIFO to /dev/null, with SOAK_THREADS row bands (default 1). The frames are
a short clip rendered once by `fxd-map render`, repeated by a generator
(cat in a loop, cut to the exact length by head -c). Every SOAK_PERIOD
seconds (default 0.2) it samples VmRSS and VmHWM from /proc/PID/status and
the bytes written from /proc/PID/io (so the frames done so far).

It prints the RSS at the first sample, at the end of the warm-up (the
first sample after SOAK_WARMUP frames, default 1000), its peak after the
warm-up, the last sample and the final VmHWM, and the time taken. Memory
is flat when the peak RSS after the warm-up exceeds the RSS at its end by
less than SOAK_LIMIT_KB (default 1024 kB).

The tools come from FXD_BIN (default build/<gcc -dumpmachine>/bin).

Exit codes:
  0  memory stayed flat, every frame came out
  1  memory grew by SOAK_LIMIT_KB or more after the warm-up
  2  usage error, or the map or clip could not be made
  3  fxd-apply failed, or wrote another number of frames than it was given
EOF
}
set -u
case "${1:-}" in
  -h|--help) usage; exit 0 ;;
  "") ;;
  *) usage >&2; exit 2 ;;
esac

bin=${FXD_BIN:-build/$(${CC:-gcc} -dumpmachine 2>/dev/null || echo unknown)/bin}
frames=${SOAK_FRAMES:-100000}
size=${SOAK_SIZE:-320x240}
chroma=${SOAK_CHROMA:-jpeg}
threads=${SOAK_THREADS:-1}
period=${SOAK_PERIOD:-0.2}
warmup=${SOAK_WARMUP:-1000}
limit=${SOAK_LIMIT_KB:-1024}
clip_frames=50

for v in "$frames" "$threads" "$warmup" "$limit"; do
  case "$v" in ''|*[!0-9]*) echo "soak: not a number: '$v'" >&2; exit 2 ;; esac
done
case "$chroma" in jpeg|mono) ;; *) echo "soak: SOAK_CHROMA is jpeg or mono" >&2; exit 2 ;; esac
w=${size%x*}; h=${size#*x}
case "$w$h" in ''|*[!0-9]*) echo "soak: SOAK_SIZE is WxH" >&2; exit 2 ;; esac
[ -x "$bin/fxd-map" ] && [ -x "$bin/fxd-apply" ] \
  || { echo "soak: no fxd-map/fxd-apply in $bin (set FXD_BIN, or make soak)" >&2; exit 2; }

dir=$(mktemp -d "${TMPDIR:-/tmp}/fxd-soak-XXXXXX") || exit 2
gen=""; apid=""
cleanup() {
  [ -n "$apid" ] && kill "$apid" 2>/dev/null
  [ -n "$gen" ] && kill "$gen" 2>/dev/null
  rm -rf "$dir"
}
trap cleanup EXIT
trap 'exit 2' INT TERM HUP

if [ "$chroma" = mono ]; then
  mapchroma=""; tag=mono; fb=$((w * h)); ofb=$fb
else
  mapchroma="--chroma jpeg"; tag=jpeg
  fb=$((w * h + 2 * ((w + 1) / 2) * ((h + 1) / 2))); ofb=$fb
fi
"$bin/fxd-map" gen --src "$size" --fov 180 --out "$size" --hfov 100 $mapchroma \
  -o "$dir/soak.fxdmap" 2>"$dir/gen.txt" \
  || { cat "$dir/gen.txt" >&2; echo "soak: fxd-map gen failed" >&2; exit 2; }
"$bin/fxd-map" render --src "$size" --fov 180 --y4m "$dir/clip.y4m" --frames "$clip_frames" \
  --chroma "$tag" 2>"$dir/render.txt" \
  || { cat "$dir/render.txt" >&2; echo "soak: fxd-map render failed" >&2; exit 2; }

# The clip's header line, then its frames ("FRAME\n" + data each) alone.
hdr=$(head -n 1 "$dir/clip.y4m" | wc -c)
clip_len=$(wc -c < "$dir/clip.y4m")
[ "$clip_len" -eq $((hdr + clip_frames * (6 + fb))) ] \
  || { echo "soak: unexpected clip layout ($clip_len bytes)" >&2; exit 2; }
head -c "$hdr" "$dir/clip.y4m" > "$dir/header"
tail -c +"$((hdr + 1))" "$dir/clip.y4m" > "$dir/body"
rm -f "$dir/clip.y4m"
total=$((hdr + frames * (6 + fb)))
mkfifo "$dir/in.fifo" || exit 2

echo "soak: $frames frames of $size ($tag) through $bin/fxd-apply --threads $threads," \
     "sampling every $period s"
t0=$(date +%s.%N)
{ cat "$dir/header"; while cat "$dir/body"; do :; done; } 2>/dev/null | head -c "$total" \
  > "$dir/in.fifo" &
gen=$!
"$bin/fxd-apply" -m "$dir/soak.fxdmap" --threads "$threads" -i "$dir/in.fifo" -o - \
  > /dev/null 2> "$dir/apply.txt" &
apid=$!

# Samples: frames written (from wchar), VmRSS, VmHWM (kB).
first_rss=""; warm_rss=""; warm_frames=""; peak=0; last_rss=""; last_hwm=""; last_frames=0
nsamples=0
while kill -0 "$apid" 2>/dev/null; do
  rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/$apid/status" 2>/dev/null)
  hwm=$(awk '/^VmHWM:/ { print $2 }' "/proc/$apid/status" 2>/dev/null)
  wchar=$(awk '/^wchar:/ { print $2 }' "/proc/$apid/io" 2>/dev/null)
  if [ -n "$rss" ] && [ -n "$hwm" ] && [ -n "$wchar" ]; then
    nsamples=$((nsamples + 1))
    # the view has the clip's size, so the output header is the clip's
    done_frames=$(( wchar > hdr ? (wchar - hdr) / (6 + ofb) : 0 ))
    [ -z "$first_rss" ] && first_rss=$rss
    if [ -z "$warm_rss" ]; then
      if [ "$done_frames" -ge "$warmup" ]; then warm_rss=$rss; warm_frames=$done_frames; peak=$rss; fi
    elif [ "$rss" -gt "$peak" ]; then
      peak=$rss
    fi
    last_rss=$rss; last_hwm=$hwm; last_frames=$done_frames
  fi
  sleep "$period"
done
wait "$apid"; rc=$?
apid=""
wait "$gen" 2>/dev/null
gen=""
t1=$(date +%s.%N)
secs=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')

summary=$(tail -n 1 "$dir/apply.txt")
if [ "$rc" != 0 ] || ! grep -q "^fxd-apply: $frames frames in, $frames frames out" "$dir/apply.txt"; then
  cat "$dir/apply.txt" >&2
  echo "soak: fxd-apply exit $rc; wanted '$frames frames in, $frames frames out'" >&2
  exit 3
fi
echo "soak: $summary"
echo "soak: $frames frames in $secs s, $nsamples samples"
if [ -z "$warm_rss" ]; then
  echo "soak: no sample after the warm-up of $warmup frames (run too short to judge):" \
       "first RSS ${first_rss:-?} kB, last ${last_rss:-?} kB (at frame $last_frames)"
  exit 0
fi
growth=$((peak - warm_rss))
echo "soak: VmRSS first sample ${first_rss} kB; after warm-up (frame $warm_frames) ${warm_rss} kB;" \
     "peak after warm-up ${peak} kB; last sample (frame $last_frames) ${last_rss} kB;" \
     "VmHWM ${last_hwm} kB"
if [ "$growth" -lt "$limit" ]; then
  echo "soak: flat: growth after warm-up ${growth} kB < ${limit} kB"
  exit 0
fi
echo "soak: NOT flat: growth after warm-up ${growth} kB >= ${limit} kB" >&2
exit 1
