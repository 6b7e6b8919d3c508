# Example Snakemake profile for a SLURM cluster (snakemake >= 8).
# Needs the executor plugin, which is not a postflight dependency:
#     pip install snakemake-executor-plugin-slurm
# Use it as the workflow profile, which *replaces* workflow/profiles/default:
#     snakemake --workflow-profile workflow/profiles/slurm
# (with `--profile workflow/profiles/slurm` the default workflow profile is loaded too and
# its keys take precedence over the ones below.)
# Replace the <...> placeholders with your site's partition and account. Each rule
# declares `threads` and `resources` (mem_mb, runtime in minutes) in the Snakefile, so
# only the defaults below apply to rules that do not; light rules are `localrules` and
# run on the submitting node.
executor: slurm
jobs: 50                      # at most 50 jobs queued or running at once
latency-wait: 60              # s to wait for outputs on a shared file system
printshellcmds: true
show-failed-logs: true
rerun-triggers: [mtime, params, input, code, software-env]
default-resources:
  slurm_partition: "<partition>"
  slurm_account: "<account>"
  mem_mb: 4000
  runtime: 60                 # minutes
# Per-rule overrides, e.g. the hypothesis fits (ensembles of simulations):
set-resources:
  simulate_hypothesis:
    mem_mb: 8000
    runtime: 120
