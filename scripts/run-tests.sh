#!/bin/sh
# run-tests.sh TEST... - run each cmocka suite (under $RUNNER when set),
# list every test that skipped, and print a summary line; exits non-zero if
# any suite failed.
#
# A skip is allowed when tests/skips-allowed.txt has a line for it (suite,
# test, when, reason; `when` is `always`, or `qemu` for a skip that only a
# run under qemu-user may take). With FXD_STRICT=1 (make check STRICT=1, as
# CI runs it) any other skip fails the run; without it, it is listed as
# "not allowed" and the run passes.
set -u
strict=${FXD_STRICT:-0}
allowed=${FXD_SKIPS_ALLOWED:-tests/skips-allowed.txt}
case "${RUNNER:-}" in *qemu*) under=qemu ;; *) under=native ;; esac
pass=0; fail=0; failed=""; skips=""; bad=0
log=$(mktemp) || exit 1
trap 'rm -f "$log" "$log.rc"' EXIT
for t in "$@"; do
  echo "== $t"
  # cmocka writes its report to standard output: keep a copy to read the skips
  { ${RUNNER:-} "$t" 2>&1; echo $? > "$log.rc"; } | tee "$log"
  if [ "$(cat "$log.rc")" = 0 ]; then pass=$((pass + 1)); else fail=$((fail + 1)); failed="$failed $t"; fi
  suite=${t##*/}
  # "[  SKIPPED ] name", each name once (cmocka lists them again at the end)
  for name in $(sed -n 's/^\[  SKIPPED \] \([A-Za-z0-9_]*\)$/\1/p' "$log" | sort -u); do
    why=$(awk -v s="$suite" -v n="$name" -v u="$under" \
      '$1 == s && $2 == n && ($3 == "always" || $3 == u) { $1 = $2 = $3 = ""; sub(/^ +/, ""); print; exit }' \
      "$allowed" 2>/dev/null)
    if [ -n "$why" ]; then
      skips="$skips
  $suite: $name (allowed: $why)"
    else
      bad=$((bad + 1))
      skips="$skips
  $suite: $name (NOT ALLOWED: not in $allowed for a $under run)"
    fi
  done
done
if [ -n "$skips" ]; then echo "skipped tests:$skips"; fi
if [ "$strict" = 1 ] && [ "$bad" -gt 0 ]; then
  echo "strict: $bad skipped test(s) that $allowed does not allow"
  fail=$((fail + 1)); failed="$failed (skips)"
fi
echo "suites: $pass passed, $fail failed"
[ "$fail" = 0 ] || { echo "failed suites:$failed"; exit 1; }
