#!/bin/sh
# The output policy, tried as a user would (issue 12): bullseye never deletes or
# overwrites a folder it did not write, refuses a second writer, and leaves nothing
# behind when interrupted. Usage: cli_output_policy.sh BULLSEYE WORKDIR
set -u
bullseye="$1"
work="$2"
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work" || fail "cannot make $work"
cd "$work" || fail "cannot enter $work"
"$bullseye" phantom --out phantom --seed 2 --no-dicom > /dev/null || fail "phantom"
plan() { "$bullseye" plan phantom/case.yaml --budget 5 --iterations 300 --threads 1 --no-render --no-report --quiet "$@"; }

# 1. A folder of someone else's is refused, untouched, with one line and exit 2.
mkdir -p thesis && echo "four years of work" > thesis/thesis.txt
plan --out thesis > out1.txt 2> err1.txt
code=$?
[ "$code" -eq 2 ] || fail "foreign --out: exit $code, expected 2 ($(cat err1.txt))"
[ "$(wc -l < err1.txt)" -eq 1 ] || fail "foreign --out: stderr is not one line: $(cat err1.txt)"
grep -q "holds files bullseye did not write" err1.txt || fail "foreign --out: message: $(cat err1.txt)"
[ "$(cat thesis/thesis.txt)" = "four years of work" ] || fail "foreign --out: thesis.txt changed"
[ "$(ls -A thesis)" = "thesis.txt" ] || fail "foreign --out: files added: $(ls -A thesis)"
ls -A | grep -q "partial\|\.lock" && fail "foreign --out: leftovers: $(ls -A)"

# 2. --out . in a folder with files is refused too.
(cd thesis && plan --out . > /dev/null 2>&1)
[ $? -eq 2 ] || fail "--out . was not refused"
[ -f thesis/thesis.txt ] || fail "--out . touched the folder"

# 3. --force moves it aside, never deletes it.
plan --out thesis --force > out3.txt 2> err3.txt || fail "--force: exit $? ($(cat err3.txt))"
[ -f thesis/results.json ] && [ -f thesis/bullseye-output.json ] || fail "--force: no output"
aside=$(ls -d thesis.moved-* 2> /dev/null | head -n 1)
[ -n "$aside" ] && [ "$(cat "$aside/thesis.txt")" = "four years of work" ] ||
  fail "--force: the foreign folder was not kept aside"
grep -q "nothing was deleted" err3.txt || fail "--force: not said where it went"

# 4. bullseye's own output is replaced, without --force.
plan --out thesis > /dev/null 2>&1 || fail "replacing its own output failed"
[ "$(ls -d thesis.moved-* | wc -l)" -eq 1 ] || fail "its own output was moved aside"

# 4b. A file added to bullseye's output since is someone else's: refused by name.
echo "my notes" > thesis/notes.txt
plan --out thesis > /dev/null 2> err4.txt
code=$?
[ "$code" -eq 2 ] || fail "added file: exit $code, expected 2 ($(cat err4.txt))"
grep -q "holds files bullseye did not write (notes.txt)" err4.txt ||
  fail "added file: message: $(cat err4.txt)"
[ "$(cat thesis/notes.txt)" = "my notes" ] || fail "added file: notes.txt changed"
rm thesis/notes.txt
plan --out thesis > /dev/null 2>&1 || fail "without the added file it is bullseye's again"
# An output from before the manifest (a bullseye results.json) with a user's files in
# it is refused as well; one with only bullseye's names is replaced.
mkdir -p old && cp thesis/results.json old/ && echo "draft" > old/draft.txt &&
  echo x > old/more.txt
plan --out old > /dev/null 2> err4b.txt
code=$?
[ "$code" -eq 2 ] || fail "old output with user files: exit $code ($(cat err4b.txt))"
grep -q "(draft.txt and 1 more)" err4b.txt || fail "old output: message: $(cat err4b.txt)"
rm old/draft.txt old/more.txt
plan --out old > /dev/null 2>&1 || fail "an old output of bullseye's alone was not replaced"
[ -f old/bullseye-output.json ] || fail "old output: not replaced"

# 5. A second writer is refused while the first holds the lock (an flock held by
# flock(1) here, naming this shell as bullseye does itself).
printf 'pid %s on %s\n' $$ "$(hostname)" > .planned.lock
flock -o .planned.lock sleep 30 > /dev/null 2>&1 &  # -o: flock holds the lock, not sleep
holder=$!
sleep 0.5
plan --out planned > /dev/null 2> err5.txt
code=$?
kill $holder; wait $holder 2> /dev/null
[ "$code" -eq 2 ] || fail "locked: exit $code, expected 2"
grep -q "another bullseye run (pid $$ on " err5.txt || fail "locked: message: $(cat err5.txt)"
[ ! -e planned ] || fail "locked: the destination was written"
# A lock file left by a process that is gone (no longer locked) is taken.
echo "pid 999999 on elsewhere" > .planned.lock
plan --out planned > /dev/null 2>&1 || fail "stale lock: not taken over"
[ ! -e .planned.lock ] || fail "stale lock: not released"

# 6. SIGTERM and SIGINT mid-run leave no staging folder, no lock, no destination.
for sig in TERM INT; do
  "$bullseye" plan phantom/case.yaml --out "interrupted-$sig" --budget 60 --threads 1 --quiet \
    --no-render --no-report > /dev/null 2>&1 &
  pid=$!
  for _ in 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20; do
    ls -A | grep -q "interrupted-$sig.partial" && break
    sleep 0.25
  done
  sleep 1
  kill -s "$sig" "$pid"
  wait "$pid"
  code=$?
  [ "$code" -ne 0 ] || fail "SIG$sig: the run claimed success"
  ls -A | grep -q "interrupted-$sig" && fail "SIG$sig: leftovers: $(ls -A | grep interrupted)"
done
# 7. An interrupted experiment keeps its finished runs, and nothing half-written; a
# second run of the same command does only the rest.
experiment() {
  "$bullseye" experiment phantom/case.yaml --out exp --targets 0 --runs 3 --budget 1 \
    --variants rrt-funnel --threads 1 "$@"
}
# Started directly, not through the function: $! must be bullseye's own pid.
"$bullseye" experiment phantom/case.yaml --out exp --targets 0 --runs 3 --budget 1 \
  --variants rrt-funnel --threads 1 > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 120); do
  [ "$(ls exp/runs 2> /dev/null | wc -l)" -ge 1 ] && break
  sleep 0.25
done
kill -s TERM "$pid"
wait "$pid"
[ $? -ne 0 ] || fail "experiment SIGTERM: the run claimed success"
kept=$(ls exp/runs | wc -l)
[ "$kept" -ge 1 ] && [ "$kept" -lt 6 ] || fail "experiment SIGTERM: $kept finished runs kept"
[ -z "$(ls -A exp/runs | grep partial)" ] || fail "experiment SIGTERM: partial files left"
experiment > exp-out.txt 2> exp-err.txt || fail "experiment resume: $(cat exp-err.txt)"
grep -q "^Ran $((6 - kept)) runs" exp-out.txt || fail "experiment resume redid runs: $(cat exp-out.txt)"
[ "$(ls exp/runs | wc -l)" -eq 6 ] || fail "experiment resume: not every run is there"
echo "output policy: all checks passed"
