# Cases on Dask through joblib's dask backend (pip install -e ".[dask]").
# parallel.dask_address=tcp://host:8786 uses a running scheduler (`dask scheduler`) and its
# workers (`dask worker tcp://host:8786 --nthreads 1`); null starts a LocalCluster of n_jobs
# single-thread worker processes. Workers need this package and the same MECHSWEEP_TASKS;
# with record=true they write recordings below output_dir, so that must be a shared folder.
defaults:
  - _base
  - _self_
backend: dask
