# Everything in this process, one case after the other (debugging, profiling).
defaults:
  - _base
  - _self_
n_jobs: 1
backend: sequential
