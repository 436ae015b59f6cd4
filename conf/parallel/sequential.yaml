# Everything in this process, one case after the other (debugging, profiling).
n_jobs: 1
backend: sequential
mode: cases
batch_cases: 5000
inner_n_jobs: 1
