"""mechsweep pipeline: Hydra configs -> cases -> joblib -> Parquet rows + rerun recordings.

``load_results``, ``load_series``, ``load_table`` and ``StoreError`` are
:mod:`pipeline.store`'s, imported on first use (so that importing a part of the pipeline,
e.g. in a worker process, does not import the store's readers).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__all__ = ["StoreError", "load_results", "load_series", "load_table"]

if TYPE_CHECKING:
    from pipeline.store import StoreError, load_results, load_series, load_table


def __getattr__(name: str) -> Any:
    if name in __all__:
        from pipeline import store

        return getattr(store, name)
    raise AttributeError(f"module 'pipeline' has no attribute {name!r}")
