#!/bin/sh
# run.sh HARNESS... - run each libFuzzer harness binary for $FUZZ_SECONDS
# seconds (make fuzz). Corpus: $FUZZ_DIR/corpus/NAME (new inputs go there),
# seeded from tests/fuzz/seeds/NAME and tests/fuzz/regress/NAME. Prints the
# executions of each (libFuzzer's stat::number_of_executed_units) and a
# table; a crash, leak, timeout or out-of-memory leaves its input in
# $FUZZ_DIR/NAME-crash-... (leak-, timeout-, oom-) and makes the run fail
# after the others have run. $FUZZ_FLAGS: more libFuzzer flags.
set -u
secs=${FUZZ_SECONDS:-60}
dir=${FUZZ_DIR:-build/fuzz}
flags=${FUZZ_FLAGS:-}
case "$secs" in ''|*[!0-9]*) echo "fuzz: FUZZ_SECONDS must be a number of seconds" >&2; exit 2 ;; esac
if [ "$secs" = 0 ]; then echo "fuzz: FUZZ_SECONDS=0, harnesses built, not run"; exit 0; fi
table=""
total=0
failed=""
for b in "$@"; do
  n=$(basename "$b")
  mkdir -p "$dir/corpus/$n" "$dir/log"
  dirs=""
  for d in "tests/fuzz/seeds/$n" "tests/fuzz/regress/$n"; do [ -d "$d" ] && dirs="$dirs $d"; done
  log="$dir/log/$n.log"
  echo "== $n, $secs s"
  # -timeout: one input running this long is a hang; -rss_limit_mb: libFuzzer's default
  # $flags and $dirs split on spaces on purpose (paths of this tree have none)
  "$b" -max_total_time="$secs" -timeout=60 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$dir/$n-" $flags "$dir/corpus/$n" $dirs >"$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  [ -n "$execs" ] || execs=0
  corpus=$(ls "$dir/corpus/$n" | wc -l | tr -d ' ')
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 | sed 's/cov: //')
  if [ "$rc" = 0 ]; then
    res=ok
  else
    res="FAILED (exit $rc)"
    failed="$failed $n"
    grep -E 'ERROR:|SUMMARY:|Test unit written to|==[0-9]+==' "$log" | head -n 20
    echo "   log: $log"
  fi
  echo "   $n: $execs executions, coverage ${cov:-?}, corpus $corpus, $res"
  total=$((total + execs))
  table="$table$(printf '%-20s %12s %8s %8s  %s' "$n" "$execs" "${cov:-?}" "$corpus" "$res")
"
done
echo
printf '%-20s %12s %8s %8s  %s\n' harness executions coverage corpus result
printf '%s' "$table"
printf '%-20s %12s\n' total "$total"
[ -z "$failed" ] || { echo "fuzz: failed:$failed (inputs in $dir/)"; exit 1; }
