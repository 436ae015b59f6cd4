# Whole grids as numpy arrays: tasks with a run_batch solve many cases per call.
defaults:
  - _base
  - _self_
n_jobs: 1
backend: sequential
mode: vectorized
batch_cases: 10000  # cases per batch; measured best of 5k/10k/20k on 200k hydraulic_relief cases (2026-12-15)
