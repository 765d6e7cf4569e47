# Snakemake's own Slurm support (snakemake >= 7.19, --slurm): every rule is a Slurm
# job with the threads, memory (mem_mb) and time (runtime, minutes) the Snakefile
# gives it from workflow/config.yaml's measured peaks. Use:
#   snakemake -s workflow/Snakefile --profile workflow/profiles/slurm
# Set the account and partition of your cluster below (or on the command line with
# --default-resources slurm_account=... slurm_partition=...).
slurm: true
jobs: 50                 # jobs queued at once
latency-wait: 60         # shared file systems show outputs late
rerun-incomplete: true   # an interrupted job is redone; finished ones are kept
keep-going: true         # one failed case does not stop the others
printshellcmds: true
default-resources:
  - slurm_account=YOUR_ACCOUNT
  - slurm_partition=YOUR_PARTITION
  - mem_mb=2000
  - runtime=30
