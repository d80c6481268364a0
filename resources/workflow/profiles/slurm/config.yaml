# snakemake --profile profiles/slurm: every job submitted to Slurm with sbatch (Snakemake's
# native --slurm executor, 7.19 and later), with the rules' threads, mem_mb and runtime. Jobs
# go to the cluster's default partition; to choose one (and an account, where the cluster
# keeps accounts), add for example:
#   default-resources:
#     - slurm_partition=batch
#     - slurm_account=mapping
slurm: true
jobs: 100
rerun-incomplete: true
keep-going: true
printshellcmds: true
latency-wait: 30
# Snakemake 7.21 treats any higher rate as 0.03 checks per second (one per 33 s).
max-status-checks-per-second: 1
