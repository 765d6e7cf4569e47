#!/bin/sh
# Disk faults, tried as a user meets them (issue 12): a full disk gives exit 1, one
# line naming the file and "No space left on device", and leaves the previous output
# exactly as it was, with no staging folder or lock behind; a destination whose parent
# is read-only gives exit 2. The full disk is a small tmpfs where this machine lets
# the test mount one, and always, in addition, an LD_PRELOAD fault injector that fails
# every write after N bytes, for N across the whole run (the lock, results.json, the
# renders, the report, the exports).
# Usage: cli_disk_faults.sh BULLSEYE PRELOAD_LIBRARY WORKDIR
set -u
bullseye="$1"
preload="$2"
work="$3"
fail() { echo "FAIL: $*" >&2; exit 1; }
if [ -d "$work/tmpfs" ]; then umount "$work/tmpfs" 2> /dev/null; fi
rm -rf "$work" && mkdir -p "$work" || fail "cannot make $work"
cd "$work" || fail "cannot enter $work"
work=$(pwd -P)
"$bullseye" phantom --out phantom --seed 2 --no-dicom > /dev/null || fail "phantom"
plan() {
  "$bullseye" plan phantom/case.yaml --budget 5 --iterations 300 --threads 1 --quiet "$@"
}
snapshot() { (cd "$1" && find . -type f | LC_ALL=C sort | xargs md5sum); }
leftovers() { ls -A "$1" | grep -E "\.partial|\.previous|\.lock$"; }

# expect_full_disk LABEL DEST COMMAND...: runs it, expects the full-disk outcome.
expect_full_disk() {
  label="$1"
  dest="$2"
  shift 2
  before=$(snapshot "$dest")
  "$@" > out.txt 2> err.txt
  code=$?
  [ "$code" -eq 1 ] || fail "$label: exit $code, expected 1 ($(cat err.txt))"
  [ "$(wc -l < err.txt)" -eq 1 ] || fail "$label: stderr is not one line: $(cat err.txt)"
  grep -q "No space left on device" err.txt || fail "$label: message: $(cat err.txt)"
  [ "$(snapshot "$dest")" = "$before" ] || fail "$label: the previous output changed"
  parent=$(dirname "$dest")
  [ -z "$(leftovers "$parent")" ] || fail "$label: left behind: $(leftovers "$parent")"
}

# Outputs go to disk/, the only folder the injector fails; the logs stay outside it.
mkdir -p disk
plan --out disk/result > /dev/null 2> err.txt || fail "first plan: $(cat err.txt)"
[ -f disk/result/report.html ] && [ -d disk/result/renders ] && [ -d disk/result/exports ] ||
  fail "first plan: not a full output ($(ls disk/result))"
total=$(du -sb disk/result | cut -f1)

# 1. Injected: the disk fills after 0, 100, 10 kB, ... bytes of this run.
for after in 0 100 10000 100000 $((total / 4)) $((total / 2)) $((total * 9 / 10)); do
  expect_full_disk "plan, full after $after of $total bytes" disk/result \
    env LD_PRELOAD="$preload" BULLSEYE_TEST_ENOSPC_UNDER="$work/disk/" \
    BULLSEYE_TEST_ENOSPC_AFTER="$after" "$bullseye" plan phantom/case.yaml --out disk/result \
    --budget 5 --iterations 300 --threads 1 --quiet
done
"$bullseye" phantom --out disk/phantom --seed 2 --no-dicom > /dev/null || fail "phantom copy"
expect_full_disk "phantom, full after 200 kB" disk/phantom \
  env LD_PRELOAD="$preload" BULLSEYE_TEST_ENOSPC_UNDER="$work/disk/" \
  BULLSEYE_TEST_ENOSPC_AFTER=200000 "$bullseye" phantom --out disk/phantom --seed 3 --no-dicom
# With room for everything the same run succeeds: the injector is not what fails it.
env LD_PRELOAD="$preload" BULLSEYE_TEST_ENOSPC_UNDER="$work/disk/" \
  BULLSEYE_TEST_ENOSPC_AFTER=$((total * 4)) "$bullseye" plan phantom/case.yaml --out disk/result \
  --budget 5 --iterations 300 --threads 1 --quiet > /dev/null 2> err.txt ||
  fail "plan with room to spare: $(cat err.txt)"

# 2. A real full disk and a read-only parent, on a small tmpfs, where mounting works.
mkdir -p tmpfs
# Room for the previous output and about as much again, which the filler then takes.
if mount -t tmpfs -o "size=$((total * 2 / 1024 + 1024))k" tmpfs "$work/tmpfs" 2> /dev/null; then
  trap 'umount "$work/tmpfs" 2> /dev/null' EXIT
  cp -r disk/result tmpfs/result || fail "copy to tmpfs"
  dd if=/dev/zero of=tmpfs/filler bs=65536 > /dev/null 2>&1  # until the disk is full
  expect_full_disk "plan on a full tmpfs" "$work/tmpfs/result" \
    "$bullseye" plan phantom/case.yaml --out "$work/tmpfs/result" --budget 5 \
    --iterations 300 --threads 1 --quiet
  rm -f tmpfs/filler
  mkdir tmpfs/parent || fail "mkdir on tmpfs"
  mount -o remount,ro "$work/tmpfs" || fail "remount read-only"
  plan --out "$work/tmpfs/parent/result" > /dev/null 2> err.txt
  code=$?
  [ "$code" -eq 2 ] || fail "read-only parent: exit $code, expected 2 ($(cat err.txt))"
  grep -q "cannot write beside it" err.txt || fail "read-only parent: message: $(cat err.txt)"
  umount "$work/tmpfs" || fail "umount"
  trap - EXIT
  echo "full disk and read-only parent checked on a tmpfs"
elif [ "$(id -u)" -ne 0 ]; then
  mkdir -p readonly && chmod a-w readonly
  plan --out readonly/result > /dev/null 2> err.txt
  code=$?
  chmod u+w readonly
  [ "$code" -eq 2 ] || fail "read-only parent: exit $code, expected 2 ($(cat err.txt))"
  echo "no tmpfs here (mount not permitted): the full disk was injected only"
else
  echo "no tmpfs here (mount not permitted, running as root): the full disk was injected" \
    "only and the read-only parent is not checked"
fi
echo "disk faults: all checks passed"
