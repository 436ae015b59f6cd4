# Hydra multirun jobs as a Slurm job array (pip install "mechsweep[slurm]"):
#   python -m pipeline -m hydra/launcher=slurm task=hydraulic_relief \
#       task.Q_u=0,0.0005,0.0025 output_dir=/shared/sweep hydra.launcher.partition=cpu
# Each Hydra job is one mechsweep run (its cases fanned out by `parallel` inside the job)
# and writes its own part files into output_dir, which must be on a file system that every
# node sees. Extends the plugin's `submitit_slurm` (its schema type-checks every field; the
# plugin's other fields, e.g. qos, account, constraint, gres, additional_parameters, keep
# their defaults and can be set the same way); submitit passes them to sbatch.
defaults:
  - submitit_slurm
  - _self_
partition: null         # Slurm partition (null: the cluster's default)
timeout_min: 60         # wall-time limit of one job (min)
cpus_per_task: 2        # cores per job (1); keep parallel.n_jobs at most this
mem_gb: 4               # memory per node (GB)
array_parallelism: 64   # jobs of the array running at once (1)
setup: null             # shell lines run before each job, e.g. ["module load python/3.11"]
