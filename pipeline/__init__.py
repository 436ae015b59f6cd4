"""mechsweep pipeline: Hydra configs -> cases -> joblib -> Parquet rows + rerun recordings."""

from pipeline.store import StoreError, load_results, load_series, load_table

__all__ = ["StoreError", "load_results", "load_series", "load_table"]
