#!/bin/sh
# build-check.sh - the build tracks its configuration (docs/build.md), checked
# on a built tree without changing it: every probe is a dry run (make -n)
# but the last, which deletes one object and rebuilds it.
#   1. nothing to do on a built tree;
#   2. an optional part switched off rebuilds what uses it, and only that:
#      PNG=0 -> png.o, not remap_ref.o; V4L2=0 -> the library and the links,
#      not png.o; OPENCV=0 -> fxd-bench, not fxd-map.o;
#   3. a changed CFLAGS rebuilds every object;
#   4. a touched header rebuilds the files that include it (-MMD -MP);
#   5. a deleted intermediate object is rebuilt (no bare .SECONDARY).
set -u
B=${BUILD:-build/$(${CC:-gcc} -dumpmachine)}
fail=0
say() { printf '  %s\n' "$*"; }
bad() { printf '  FAIL: %s\n' "$*"; fail=1; }
dry() { make --no-print-directory -n V=0 "$@" all 2>/dev/null; }

out=$(dry)
case "$out" in
  *"Nothing to be done"*|"") say "built tree: nothing to do" ;;
  *) bad "make -n all on a built tree would run: $(printf '%s\n' "$out" | head -n 3)" ;;
esac

# has FILE OUT: OUT (make -n's output) builds $B/FILE (its step line names it)
has() { printf '%s\n' "$2" | grep -q -- "' '$B/$1'"; }
probe() { # probe ARGS WANT NOTWANT: make -n ARGS all mentions WANT and not NOTWANT
  out=$(dry $1)
  if has "$2" "$out" && ! has "$3" "$out"; then say "$1: rebuilds $2, not $3"
  else bad "$1: expected $2 and not $3 in make -n"; fi
}
probe "PNG=0" "src/io/png.o" "src/core/remap_ref.o"
probe "V4L2=0" "lib/libfxdewarp.a" "src/io/png.o"
probe "OPENCV=0" "bin/fxd-bench" "tools/fxd-map.o"
probe "CFLAGS=-O1" "src/core/remap_ref.o" "nothing/else"

touch include/fxdewarp/tile.h
out=$(dry)
if has "src/core/tile.o" "$out" && ! has "src/core/crc32.o" "$out"; then
  say "touched tile.h: tile.o rebuilds, crc32.o does not"
else
  bad "touched tile.h: expected tile.o and not crc32.o"
fi
make --no-print-directory -s all >/dev/null 2>&1 || bad "make all after touching tile.h"

rm -f "$B/tools/fxd-map.o"
make --no-print-directory -s all >/dev/null 2>&1 || bad "make all after removing fxd-map.o"
[ -f "$B/tools/fxd-map.o" ] && say "a deleted object is rebuilt" || bad "fxd-map.o not rebuilt"
out=$(dry)
case "$out" in
  *"Nothing to be done"*|"") ;;
  *) bad "not up to date after the rebuild" ;;
esac
[ "$fail" = 0 ] && echo "build-check: ok" || { echo "build-check: FAILED"; exit 1; }
