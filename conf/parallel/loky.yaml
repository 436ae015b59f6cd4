# Cases in parallel worker processes (joblib loky). Inside a case, tasks use threads.
n_jobs: 2          # number of workers (negative: joblib count, -1 = all cores)
backend: loky      # sequential | threading | loky | multiprocessing | dask
mode: cases        # cases: one case per work unit; vectorized: task run_batch where available
batch_cases: 5000  # vectorized mode: at most this many cases per batch
inner_n_jobs: 1    # workers a task may use inside one case (shooting segments, ...)
