# Hydra multirun jobs as local submitit processes (pip install "mechsweep[slurm]"): the
# launcher of `slurm` without a cluster, to try a Slurm sweep on one machine first:
#   python -m pipeline -m hydra/launcher=slurm_local task=hydraulic_relief task.Q_u=0,0.001
# Extends the plugin's `submitit_local`.
defaults:
  - submitit_local
  - _self_
timeout_min: 60         # wall-time limit of one job (min)
cpus_per_task: 2        # cores per job (1); keep parallel.n_jobs at most this
mem_gb: 4               # memory per job (GB)
