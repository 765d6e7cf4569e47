#!/bin/sh
# experiment --shard K/N and experiment merge through the command (issue 17): two
# shards merged give the unsharded runs.csv byte for byte (with --iterations), a bad
# shard and an incomplete merge are one-line errors with exit code 2.
# Usage: cli_experiment_shards.sh BULLSEYE WORK
set -u
bullseye="$1"
work="$2"
fail() { echo "cli_experiment_shards: $*" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
cd "$work" || exit 1
"$bullseye" phantom --out phantom --seed 4 --no-dicom > /dev/null || fail "phantom"
run() {
  "$bullseye" experiment phantom/case.yaml --targets 2 --runs 1 --iterations 800 \
    --variants rrt-funnel,rrt-funnel-potential --no-cache "$@" > /dev/null 2> err.txt ||
    fail "experiment $*: $(cat err.txt)"
}
run --out whole
run --out part1 --shard 1/2
run --out part2 --shard 2/2
[ -e part1/runs.csv ] && fail "a shard wrote runs.csv"
"$bullseye" experiment merge part2 part1 --out merged > out.txt 2> err.txt ||
  fail "merge: $(cat err.txt)"
grep -q "Merged 4 runs from 2 shards" out.txt || fail "merge said: $(cat out.txt)"
cmp -s whole/runs.csv merged/runs.csv || fail "merged runs.csv differs: $(diff whole/runs.csv merged/runs.csv | head -5)"
for f in summary.csv summary.md convergence.png experiment.json; do
  [ -s "merged/$f" ] || fail "merged/$f missing"
done

expect_error() {  # TEXT COMMAND...: exit code 2 and one line of stderr holding TEXT
  text="$1"
  shift
  "$@" > /dev/null 2> err.txt
  code=$?
  [ "$code" -eq 2 ] || fail "$*: exit $code, expected 2: $(cat err.txt)"
  [ "$(wc -l < err.txt)" -eq 1 ] || fail "$*: stderr is not one line: $(cat err.txt)"
  grep -q -- "$text" err.txt || fail "$*: stderr lacks '$text': $(cat err.txt)"
}
expect_error "--shard: '3/2'" "$bullseye" experiment phantom/case.yaml --out bad --shard 3/2 --no-cache
expect_error "shard 2/2 is missing" "$bullseye" experiment merge part1 --out incomplete
expect_error "is one of the shards" "$bullseye" experiment merge part1 part2 --out part1
[ -e incomplete/runs.csv ] && fail "a failed merge left runs.csv"
exit 0
