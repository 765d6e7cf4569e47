#!/bin/sh
# verify checks the circle R promises, not only U (issue 31): on the small phantom
# (the case where R once reached 11.69 mm over wall outside the funnel) verify passes
# with every sampled point of the circle certified, and an R raised in the file
# fails verify (exit 1) with the uncertified point named in RAS mm. R* is checked
# against the ceiling of any start region about its centre (issue 33).
# Usage: cli_verify_circle.sh BULLSEYE WORKDIR
set -u
bullseye="$1"
work="$2"
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work" || fail "cannot make $work"
cd "$work" || fail "cannot enter $work"
"$bullseye" phantom --out phantom --size small --no-dicom > /dev/null || fail "phantom"
"$bullseye" plan phantom/case.yaml --out out --iterations 2000 --threads 1 --seed 1 \
  --no-render --no-report > plan.txt 2>&1 || fail "plan: $(cat plan.txt)"
# Each target's summary names R, R* and the most any start region about R*'s centre holds.
grep -q "nodule-1: R = [0-9.]* mm, R\* = [0-9.]* mm (at most [0-9.]* mm there) ([0-9]* plans)" \
  plan.txt || fail "no R, R* and ceiling in the summary: $(cat plan.txt)"

# The command hands its libraries' versions down into the results (issue 32).
for library in Eigen ITK VTK assimp; do
  grep -q "\"$library\": \"[0-9]" out/results.json || fail "results.json lacks $library's version"
done

"$bullseye" verify out/results.json --samples 40 --rim-samples 20 --circle-samples 150 \
  > verify.txt 2>&1 || fail "verify of the planner's own result: $(cat verify.txt)"
grep -q "nodule-1: R .* (recomputed: same U and R)" verify.txt || fail "no R line: $(cat verify.txt)"
grep -q "  R circle: .* 150 of 150 sampled points inside it certified, 150 with a witness" verify.txt ||
  fail "circle of R not checked: $(cat verify.txt)"
grep -q "  R(5 deg) circle: .* 150 of 150 sampled points inside it certified" verify.txt ||
  fail "circle of R(5 deg) not checked: $(cat verify.txt)"
grep -q "nodule-1: R\* within the ceiling of any start region about c, [0-9.]* mm ([a-z_]*)" \
  verify.txt || fail "R* not checked against its ceiling: $(cat verify.txt)"

# R raised to 11.69 mm in the file: the circle covers wall that is not certified.
python3 - out/results.json inflated.json <<'PY' || fail "cannot edit the result"
import json, sys
result = json.load(open(sys.argv[1]))
result["targets"][0]["evaluation"]["robustness_radius_mm"] = 11.69
json.dump(result, open(sys.argv[2], "w"))
PY
"$bullseye" verify inflated.json --samples 40 --rim-samples 20 --circle-samples 150 \
  > inflated.txt 2>&1
code=$?
[ "$code" -eq 1 ] || fail "an inflated R passed verify (exit $code): $(cat inflated.txt)"
grep -q "R covers a point that is not certified: (.*) RAS mm, .* mm from p1" inflated.txt ||
  fail "the uncertified point is not named: $(cat inflated.txt)"
# A hand-damaged entry (issue 32): verify and render end with one line naming the
# file, the target and the key, exit 2, and write nothing.
python3 - out/results.json damaged.json <<'PY' || fail "cannot edit the result"
import json, sys
result = json.load(open(sys.argv[1]))
result["targets"][0]["evaluation"]["heading_robustness"][1]["robustness_radius_mm"] = "wide"
json.dump(result, open(sys.argv[2], "w"))
PY
expected="damaged.json: targets[nodule-1].evaluation.heading_robustness[1].robustness_radius_mm: must be a number"
for command in verify render; do
  if [ "$command" = render ]; then
    "$bullseye" render damaged.json --out damaged-renders > damaged.out 2> damaged.err
  else
    "$bullseye" verify damaged.json > damaged.out 2> damaged.err
  fi
  code=$?
  [ "$code" -eq 2 ] || fail "$command of a damaged result: exit $code: $(cat damaged.err)"
  [ "$(wc -l < damaged.err)" -eq 1 ] || fail "$command: not one line: $(cat damaged.err)"
  grep -qF "$expected" damaged.err || fail "$command: the key is not named: $(cat damaged.err)"
done
[ ! -e damaged-renders ] || fail "render left output for a damaged result"
echo "cli_verify_circle: ok"
