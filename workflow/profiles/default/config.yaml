# Default Snakemake profile: local execution on 2 cores.
# Snakemake >= 8 picks this up automatically as the *workflow profile* (it sits in
# workflow/profiles/default/), so `snakemake` alone uses it; `--workflow-profile none`
# disables it. Command-line options override these values, e.g. `snakemake --cores 8`.
cores: 2
printshellcmds: true
show-failed-logs: true
keep-going: false
# Re-run a job when its output is older than an input (mtime), when its set of input
# files changed (input), when its params changed (params: e.g. one hypothesis' settings
# in the config), when its shell/script code changed (code) or its software environment
# changed (software-env). The package files a stage imports are inputs of its rule
# (workflow/rules/common.smk, stage_code), so editing one re-runs that stage through `mtime`.
rerun-triggers: [mtime, params, input, code, software-env]
# No default-resources here: every rule declares its own `threads` and `resources`, and
# a workflow profile's keys would override those of a `--profile` given on the command line.
# The greedy scheduler: with hundreds of ready jobs (the validation campaign has 496) Snakemake's
# default ILP scheduler kept its own process at 57 % of a core between job completions (17.1 s of CPU
# in 30 s, py-spy: 60 % of its samples in snakemake/scheduling/milp.py), a third of what a 2-core
# machine has for the jobs. Every job here is single-threaded with small, declared resources: greedy
# packs them as well.
scheduler: greedy
# At most 300 job starts in 3 s (Snakemake's default is 100 a second): the rate limiter re-runs the
# scheduler at the end of every timespan, so with the default it ran once a second for the whole
# validation campaign, each round checking every ready job's inputs (py-spy: update_input_sizes);
# the campaign's Snakemake process used 11 min 40 s of CPU in its first 31 min. A finished job still
# triggers the next round at once. Not longer: the timer of the last round delays Snakemake's exit by
# up to one timespan (a one-job workflow took 62 s with 1000/1m, 2.1 s with the default).
max-jobs-per-timespan: "300/3s"
