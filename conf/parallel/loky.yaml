# Cases in parallel worker processes (joblib loky). Inside a case, tasks use threads.
defaults:
  - _base
  - _self_
