"""mechsweep pipeline: Hydra configs -> cases -> joblib -> Parquet rows + rerun recordings."""

from pipeline.store import load_results, load_table

__all__ = ["load_results", "load_table"]
