# Whole grids as numpy arrays: tasks with a run_batch solve many cases per call.
n_jobs: 1
backend: sequential
mode: vectorized
batch_cases: 20000
inner_n_jobs: 1
