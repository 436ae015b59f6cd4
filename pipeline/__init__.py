"""mechsweep pipeline: Hydra configs -> cases -> joblib -> Parquet rows + rerun recordings."""

from pipeline.store import load_results

__all__ = ["load_results"]
