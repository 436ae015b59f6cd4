"""Reports built from stored results (facade): the paper table, figures and pages.

The work lives in three modules: ``pipeline.paper_table`` (the paper-vs-ours comparison,
kinds, verdicts, the 25 % rule, renderings), ``pipeline.figures`` (figures drawn from stored
results and recordings) and ``pipeline.pages`` (Markdown/HTML pages, the index, the CLI).
This module keeps the names callers import.
"""

from __future__ import annotations

from pipeline.figures import (
    FIGURE_KINDS,
    FigureOutcome,
    draw_figure,
    make_figure,
    study_case_ids,
)
from pipeline.pages import build_pages, main
from pipeline.paper_table import (
    SHORT_COLUMNS,
    TABLE_COLUMNS,
    PaperRowError,
    check_paper_rows,
    compare,
    format_quantity,
    format_table,
    paper_table,
    save_paper_table,
    summary_counts,
    verdict,
)

__all__ = [
    "FIGURE_KINDS", "FigureOutcome", "PaperRowError", "SHORT_COLUMNS", "TABLE_COLUMNS",
    "build_pages", "check_paper_rows", "compare", "draw_figure", "format_quantity",
    "format_table", "main", "make_figure", "paper_table", "save_paper_table",
    "study_case_ids", "summary_counts", "verdict",
]
