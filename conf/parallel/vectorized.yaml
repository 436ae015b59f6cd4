# Whole grids as numpy arrays: tasks with a run_batch solve many cases per call.
defaults:
  - _base
  - _self_
n_jobs: 1
backend: sequential
mode: vectorized
batch_cases: 20000
