# mechsweep main config. Choose an experiment (experiment=paper, the default of
# `python -m pipeline`) or a single task (task=hydraulic_relief task.Q_u=0.001).
defaults:
  - _self_
  - parallel: loky
  - task: null
  - experiment: null

output_dir: outputs     # results/, recordings/, report/, hydra/ go below this folder
record: true            # write one rerun .rrd per case (false for big sweeps)
resume: true            # skip cases whose case_id is already stored
force: false            # recompute (and re-store) every case
progress: true          # tqdm progress bar on stderr
fail_on: [failed]       # statuses that make the exit code non-zero
flush_every: 200        # store a Parquet part after this many finished cases ...
flush_seconds: 10.0     # ... or after this many seconds (s), whichever comes first

# Single-task mode (task=...): explicit cases and a crossed grid over the task's fields.
cases: []               # e.g. [{label: a, Q_u: 0.0}]
grid: {}                # e.g. {Q_u: {start: -0.003, stop: 0.007, num: 11}} or {Q_u: [0, 0.001]}
studies: {}             # filled by experiments

hydra:
  run:
    dir: ${output_dir}/hydra/runs/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: ${output_dir}/hydra/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
