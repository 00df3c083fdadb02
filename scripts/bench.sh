#!/bin/sh
# bench.sh - the full table (`make bench`): fxd-bench on every case
# (--case all: the perspective cases A, B, C and the panoramas, equirect,
# quad and 200-degree lens users run), every format and map kind, every
# kernel on 1 and 2 threads beside cv::remap, 50 timed frames per variant
# (fxd-bench's own default is 100 frames of the standard cases); every
# figure goes to out/bench.json. docs/bench.md has the cases and figures.
#   BENCH_ARGS       more options, after the defaults (a later --case,
#                    --frames or --json wins), e.g. BENCH_ARGS="--case A
#                    --frames 1000"
#   BENCH_CALLGRIND  1: also count instructions per output pixel with
#                    valgrind --tool=callgrind (fxd-bench --callgrind; native
#                    builds only, takes minutes)
set -eu
bin=${FXD_BIN:?FXD_BIN must name the tools directory}
mkdir -p out
cg=""
if [ "${BENCH_CALLGRIND:-0}" = 1 ]; then
  if [ -n "${RUNNER:-}" ]; then
    echo "bench.sh: BENCH_CALLGRIND=1 needs a native build (RUNNER is '$RUNNER')" >&2
    exit 1
  fi
  command -v valgrind >/dev/null 2>&1 || {
    echo "bench.sh: BENCH_CALLGRIND=1 needs valgrind (Debian: apt-get install valgrind)" >&2
    exit 1
  }
  cg=--callgrind
fi
# shellcheck disable=SC2086 # BENCH_ARGS is a list of words
exec ${RUNNER:-} "$bin/fxd-bench" --case all --frames 50 --json out/bench.json $cg \
  ${BENCH_ARGS:-}
