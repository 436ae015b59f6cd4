# Cases on a Dask cluster through joblib's dask backend (pip install -e .[dask]).
# dask_address: null starts a LocalCluster of n_jobs workers; give tcp://host:8786 for a cluster.
n_jobs: 2
backend: dask
mode: cases
batch_cases: 5000
inner_n_jobs: 1
dask_address: null
