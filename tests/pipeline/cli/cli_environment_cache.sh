#!/bin/sh
# The environment cache through the command (docs/environment-cache.md): a second
# inspect hits, a damaged entry is one warning and a rebuild (exit 0), --no-cache
# and plan's results.json say what happened. Usage: cli_environment_cache.sh BULLSEYE WORK
set -u
bullseye="$1"
work="$2"
fail() { echo "cli_environment_cache: $*" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
cd "$work" || exit 1
"$bullseye" phantom --out phantom --seed 4 --no-dicom > /dev/null || fail "phantom"
outcome() { sed -n 's/^environment cache: \([a-z]*\).*/\1/p' "$1"; }

"$bullseye" inspect phantom/case.yaml --cache-dir cache > first.txt 2> err.txt || fail "first: $(cat err.txt)"
[ "$(outcome first.txt)" = miss ] || fail "first inspect: $(grep 'environment cache' first.txt)"
"$bullseye" inspect phantom/case.yaml --cache-dir cache > second.txt 2> err.txt || fail "second"
[ "$(outcome second.txt)" = hit ] || fail "second inspect: $(grep 'environment cache' second.txt)"
[ -s err.txt ] && fail "a hit printed: $(cat err.txt)"
# The same anatomy either way: everything above the stage table agrees.
sed '/^stages:/,$d' first.txt > a.txt
sed '/^stages:/,$d' second.txt > b.txt
cmp -s a.txt b.txt || fail "a hit differs from the build: $(diff a.txt b.txt | head -5)"

entry=$(ls cache/*.bullseye-anatomy)
[ "$(echo "$entry" | wc -l)" -eq 1 ] || fail "entries: $entry"
head -c 1000 "$entry" > cut && mv cut "$entry"
"$bullseye" inspect phantom/case.yaml --cache-dir cache > third.txt 2> err.txt ||
  fail "a damaged entry failed the run: $(cat err.txt)"
[ "$(outcome third.txt)" = rebuilt ] || fail "damaged entry: $(grep 'environment cache' third.txt)"
[ "$(wc -l < err.txt)" -eq 1 ] && grep -q "environment cache: .*rebuilt" err.txt ||
  fail "damaged entry warning: $(cat err.txt)"
sed '/^stages:/,$d' third.txt > c.txt
cmp -s a.txt c.txt || fail "the rebuild differs from the build"
"$bullseye" inspect phantom/case.yaml --cache-dir cache > fourth.txt 2> /dev/null
[ "$(outcome fourth.txt)" = hit ] || fail "after the rebuild: $(grep 'environment cache' fourth.txt)"

"$bullseye" inspect phantom/case.yaml --no-cache --cache-dir cache > off.txt 2> /dev/null
[ "$(outcome off.txt)" = off ] || fail "--no-cache: $(grep 'environment cache' off.txt)"

"$bullseye" plan phantom/case.yaml --out plan --cache-dir cache --budget 5 --iterations 200 \
  --threads 1 --quiet --no-render --no-report > /dev/null 2> err.txt
code=$?
[ "$code" -eq 0 ] || [ "$code" -eq 3 ] || fail "plan: exit $code ($(cat err.txt))"
grep -q '"cache": "hit"' plan/results.json || fail "results.json: $(grep '"cache"' plan/results.json)"
echo "cli_environment_cache: ok"
