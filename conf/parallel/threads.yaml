# Cases in threads (numpy/scipy release the GIL in their kernels).
n_jobs: 2
backend: threading
mode: cases
batch_cases: 5000
inner_n_jobs: 1
