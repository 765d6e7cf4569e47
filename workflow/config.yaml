# A bullseye cohort (README, "Cohorts"). Paths are relative to the folder snakemake
# runs in (the repository root in the examples).
bullseye: build/bin/bullseye  # the command; "bullseye" when installed on PATH
out: out/cohort               # everything is written below this folder
cases:                        # case files; a case's name in the outputs is its case_id
  - cases/medrad-patient1.yaml
  - cases/medrad-patient2.yaml
  - cases/medrad-patient3.yaml
plan:                         # the per-patient report: bullseye plan
  budget_s: 10
  threads: 2
experiment:                   # the paper's evaluation per case: bullseye experiment
  targets: 10                 # random targets per case (0: the case's own)
  runs: 2
  budget_s: 10                # per run, used when iterations is 0
  iterations: 0               # > 0: runs stop after this many iterations (machine-independent)
  variants: rrt-funnel,rrt-sampling
  shards: 3                   # jobs per case; each runs one part of the grid
  threads: 2                  # runs at once inside one shard
# What a cluster's scheduler is asked for, from the peaks measured on Med-RAD
# (BENCHMARKS.md: plan about 1.0 GB, experiment 0.9-1.7 GB, ingest under a minute
# cold). Time limits add the budgets to ingest_minutes (the Snakefile says how).
resources:
  plan_mem_mb: 1500
  experiment_mem_mb: 2500
  ingest_minutes: 5
