#!/bin/sh
# The cohort workflow (workflow/Snakefile, issue 17) on a two-case phantom cohort:
# snakemake --cores 2 makes every output, the cohort summary agrees with the
# per-case summaries, the index links each report, a lost shard is redone alone,
# and a dry run with the Slurm profile lists the expected jobs.
# Usage: cohort_workflow.sh BULLSEYE SOURCE_DIR WORK
set -u
bullseye="$1"
source_dir="$2"
work="$3"
fail() { echo "cohort_workflow: $*" >&2; exit 1; }
command -v snakemake > /dev/null || fail "snakemake is not installed (scripts/install-deps)"
rm -rf "$work"
mkdir -p "$work"
cd "$work" || exit 1
for n in 1 2; do
  "$bullseye" phantom --out "phantom-$n" --seed "$((n + 3))" --no-dicom > /dev/null || fail "phantom $n"
  sed -i "s/^case_id: .*/case_id: phantom-$n/" "phantom-$n/case.yaml"
done
cat > config.yaml <<CONFIG
bullseye: $bullseye
out: cohort-out
cases: [$work/phantom-1/case.yaml, $work/phantom-2/case.yaml]
plan: {budget_s: 1, threads: 1}
experiment: {targets: 2, runs: 2, budget_s: 1, iterations: 400, variants: "rrt-funnel,rrt-funnel-potential", shards: 2, threads: 1}
CONFIG
flow() { snakemake -s "$source_dir/workflow/Snakefile" --configfile config.yaml --directory "$work" "$@"; }
flow --cores 2 > run.log 2>&1 || fail "snakemake: $(tail -20 run.log)"

out=cohort-out
for case in phantom-1 phantom-2; do
  for f in plan/report.html plan/results.json experiment/shard-1/experiment.json \
    experiment/shard-2/experiment.json experiment/merged/runs.csv experiment/merged/summary.csv; do
    [ -s "$out/cases/$case/$f" ] || fail "$out/cases/$case/$f missing"
  done
done
for f in summary.csv summary.md index.html runs.csv convergence.png; do
  [ -s "$out/cohort/$f" ] || fail "$out/cohort/$f missing"
done
grep -q "Research use only" "$out/cohort/index.html" || fail "index.html lacks 'Research use only'"
for case in phantom-1 phantom-2; do
  grep -q "href=\"../cases/$case/plan/report.html\"" "$out/cohort/index.html" ||
    fail "index.html does not link $case's report"
done
# The cohort's mean R is the target-weighted mean of the cases' (4 targets of 2 cases).
python3 - "$out/cohort/summary.csv" <<'CHECK' || fail "cohort summary disagrees with the cases'"
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
header = rows[0]
mean, targets = header.index("mean_best_r_mm"), header.index("targets")
for variant in {r[1] for r in rows[1:]}:
    cases = [r for r in rows[1:] if r[1] == variant and r[0] != "cohort"]
    cohort = [r for r in rows[1:] if r[1] == variant and r[0] == "cohort"]
    assert len(cases) == 2 and len(cohort) == 1, (variant, rows)
    weighted = sum(float(r[mean]) * int(r[targets]) for r in cases) / sum(int(r[targets]) for r in cases)
    assert abs(weighted - float(cohort[0][mean])) < 1e-3, (variant, weighted, cohort)
    assert int(cohort[0][targets]) == 4, cohort
CHECK
lines=$(($(wc -l < "$out/cohort/runs.csv") - 1))
[ "$lines" -eq $((2 * 2 * 2 * 2 * 21)) ] || fail "cohort runs.csv has $lines rows"

# Resumable: with everything done nothing runs. A run stopped before one shard (and
# what needs it) had finished does that shard, its merge and the cohort, nothing else.
flow --cores 2 -n > dry.log 2>&1 || fail "dry run: $(tail -5 dry.log)"
grep -q "Nothing to be done" dry.log || fail "a finished cohort has work left: $(tail -5 dry.log)"
rm -rf "$out/cases/phantom-2/experiment/shard-1" "$out/cases/phantom-2/experiment/merged" \
  "$out/cohort"
flow --cores 2 -n > dry.log 2>&1 || fail "dry run: $(tail -5 dry.log)"
for rule in experiment_shard merge cohort; do
  grep -Eq "^$rule +1 " dry.log || fail "after a stop, $rule is not run once: $(cat dry.log)"
done
grep -Eq "^plan " dry.log && fail "a stop before the last shard reruns the plans"
grep -Eq "^total +4 " dry.log || fail "after a stop: $(cat dry.log)"
flow --cores 2 > run.log 2>&1 || fail "resume: $(tail -20 run.log)"
[ -s "$out/cohort/index.html" ] || fail "the resumed run made no index.html"

# Damaged inputs of the cohort summary: exit 2 and one line naming the file and
# the field, never a traceback, and nothing written.
summary() {
  python3 "$source_dir/workflow/scripts/cohort_summary.py" --out bad/cohort --cases phantom-1 \
    --plans bad/plan --experiments bad/experiment > bad.log 2>&1
}
expect_bad() {  # expect_bad WHAT PATTERN
  summary
  rc=$?
  [ "$rc" -eq 2 ] || fail "$1: cohort_summary exits $rc, not 2: $(cat bad.log)"
  [ "$(wc -l < bad.log)" -eq 1 ] || fail "$1: not one line: $(cat bad.log)"
  grep -q "$2" bad.log || fail "$1: '$2' not in: $(cat bad.log)"
  [ -e bad/cohort ] && fail "$1: bad/cohort made from a damaged input"
  return 0
}
fresh_copy() {
  rm -rf bad && mkdir -p bad
  cp -r "$out/cases/phantom-1/plan" bad/plan && cp -r "$out/cases/phantom-1/experiment/merged" bad/experiment
}
fresh_copy
summary || fail "cohort_summary on good inputs: $(cat bad.log)"
rm -rf bad/cohort
sed -i '3s/,[^,]*$/,wide/' bad/experiment/runs.csv
expect_bad "runs.csv" "bad/experiment/runs.csv: line 3: best_r_mm: not a number"
fresh_copy
sed -i '2s/^\([^,]*,[^,]*,[^,]*\),[^,]*/\1,x/' bad/experiment/summary.csv
expect_bad "summary.csv" "bad/experiment/summary.csv: line 2: mean_best_r_mm: not a number"
fresh_copy
printf 'variant,targets\n' > bad/experiment/summary.csv
expect_bad "summary.csv header" "summary.csv: header variant,targets"
fresh_copy
python3 -c "import json,sys; r=json.load(open(sys.argv[1])); r['targets'][0]['target_ras']='here'; json.dump(r,open(sys.argv[1],'w'))" bad/plan/results.json
expect_bad "results.json" "bad/plan/results.json: targets\[0\].target_ras"
fresh_copy
printf '[1, 2]' > bad/plan/results.json
expect_bad "results.json kind" "results.json: not a JSON object"
fresh_copy
printf '{"targets": ' > bad/plan/results.json
expect_bad "results.json syntax" "results.json: not JSON"

# A bad configuration stops the workflow before any job, naming the key.
bad_config() {  # bad_config WHAT PATTERN, with bad.yaml written
  snakemake -s "$source_dir/workflow/Snakefile" --directory "$work" -n \
    --configfile config.yaml bad.yaml > bad.log 2>&1 && fail "$1: the dry run accepted it"
  grep -q "$2" bad.log || fail "$1: '$2' not in: $(cat bad.log)"
  grep -q "Traceback" bad.log && fail "$1: a traceback: $(cat bad.log)"
  return 0
}
printf 'experiment: {shards: 0}\n' > bad.yaml
bad_config "shards 0" "config: experiment.shards: 0: must be an integer in \\[1, 10000\\]"
printf 'experiment: {runs: two}\n' > bad.yaml
bad_config "runs two" "config: experiment.runs: 'two' is not an integer"
printf 'experiment: {budget_s: .nan}\n' > bad.yaml
bad_config "budget nan" "config: experiment.budget_s: nan: must be a number in"
printf 'experiment: {runs: 5000}\n' > bad.yaml
bad_config "runs 5000" "config: experiment.runs: 5000: must be an integer in \[1, 1000\]"
printf 'experiment: {variants: "rrt-funnel, rrt-sampling"}\n' > bad.yaml
bad_config "variants with a space" "config: experiment.variants: 'rrt-funnel, rrt-sampling'"
sed 's/^case_id: .*/case_id: phantom 1/' phantom-1/case.yaml > phantom-1/spaced.yaml
printf 'cases: [%s]\n' "$work/phantom-1/spaced.yaml" > bad.yaml
bad_config "case_id with a space" "case_id 'phantom 1' is not a folder name"
printf 'cases: [%s]\n' "$work/no-such-case.yaml" > bad.yaml
bad_config "a missing case" "no-such-case.yaml: cannot read"

# The Slurm profile: a dry run from scratch lists every job with its resources.
flow -n --profile "$source_dir/workflow/profiles/slurm" --forceall > slurm.log 2>&1 ||
  fail "slurm dry run: $(tail -10 slurm.log)"
for expect in "plan +2 " "experiment_shard +4 " "merge +2 " "cohort +1 " "total +10 "; do
  grep -Eq "^$expect" slurm.log || fail "slurm dry run lacks '$expect': $(cat slurm.log)"
done
exit 0
