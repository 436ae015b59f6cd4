# mechsweep main config. Choose an experiment (experiment=paper, the default of
# `python -m pipeline`) or a single task (task=hydraulic_relief task.Q_u=0.001).
defaults:
  - _self_
  - parallel: loky
  - task: null
  - experiment: null
  - override hydra/callbacks: mechsweep   # per-job summaries, one multirun summary, exit codes
  - override hydra/help: mechsweep

output_dir: outputs     # results/, recordings/, report/, hydra/ go below this folder
store_series: true      # also write every time history as tidy Parquet (outputs/series/)
record: true            # write one rerun .rrd per case (false for big sweeps)
resume: true            # skip cases whose case_id is already stored
force: false            # recompute (and re-store) every case
retry: []               # with resume: stored statuses to recompute, e.g. [failed, not_converged]
progress: true          # tqdm progress bar on stderr
fail_on: [failed, timeout]  # statuses (of cases run now or covered from the store) -> exit code 1
max_cases: 1000000      # a sweep with more cases stops before any work (count from grid sizes)
case_timeout_s: null    # s per case (null: no limit); past it a case is stored `timeout`
flush_every: 200        # store a Parquet part after this many finished cases ...
flush_seconds: 10.0     # ... or after this many seconds (s), whichever comes first
compact_min_parts: 64   # at the end of a run, merge a dataset it wrote to once it has this
                        # many parts under 1 MiB (python -m pipeline compact; null: never)

# Single-task mode (task=...): explicit cases and a crossed grid over the task's fields.
cases: []               # e.g. [{label: a, Q_u: 0.0}]
grid: {}                # e.g. {Q_u: {start: -0.003, stop: 0.007, num: 11}} or {Q_u: [0, 0.001]}
studies: {}             # filled by experiments

hydra:
  run:
    # microseconds + pid + random token: two runs started together never share a folder
    dir: ${output_dir}/hydra/runs/${now:%Y-%m-%d_%H-%M-%S-%f}_${run_token:}
  sweep:
    dir: ${output_dir}/hydra/multirun/${now:%Y-%m-%d_%H-%M-%S-%f}_${run_token:}
    subdir: ${hydra.job.num}
  job:
    chdir: false
