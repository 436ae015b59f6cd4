# Keys shared by every parallel preset (each preset lists this file first in its defaults
# and states only what differs). Not meant to be chosen itself: pick loky, threads, ...
n_jobs: 2          # workers (negative: joblib count, -1 = all cores); dask: LocalCluster size
backend: loky      # sequential | threading | loky | multiprocessing | dask
mode: cases        # cases: one case per work unit; vectorized: task run_batch where available
batch_cases: 5000  # vectorized mode: at most this many cases per batch
inner_n_jobs: 1    # workers a task may use inside one case (shooting segments, ...)
write_overlap: true  # bool; vectorized, cases in this process: a writer thread stores a batch
                     # while the next computes (faster with series stored; +1 batch of memory)
dask_address: null # dask: scheduler address tcp://host:8786; null starts a LocalCluster
verbose: false     # dask: distributed's INFO logs (also MECHSWEEP_DASK_VERBOSE=1)
dask_timeout_s: 3.0           # dask: time (s) to reach the scheduler before a one-line error
dask_workers_timeout_s: 60.0  # dask: time (s) to wait for the first worker
