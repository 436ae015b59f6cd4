"""Every paper row of every study file says what kind of agreement it can show."""

from __future__ import annotations

import pytest
import yaml

from pipeline import paths
from pipeline.sweep import ROW_KINDS, PaperRow

STUDIES = sorted((paths.CONF_DIR / "study").glob("*.yaml"))


@pytest.mark.parametrize("path", STUDIES, ids=[p.stem for p in STUDIES])
def test_every_paper_row_has_a_kind_and_a_source(path):
    rows = (yaml.safe_load(path.read_text()) or {}).get("paper") or []
    for r in rows:
        assert r.get("kind") in ROW_KINDS, (path.name, r.get("case"), r.get("column"))
        assert str(r.get("source", "")).strip(), (path.name, r.get("case"), r.get("column"))
        PaperRow(study=path.stem, **r)  # the row parses as the pipeline parses it


def test_a_row_without_kind_is_refused():
    with pytest.raises(TypeError, match="no kind"):
        PaperRow(study="s", case="c", column="x", paper=1.0)
    with pytest.raises(TypeError, match="allowed"):
        PaperRow(study="s", case="c", column="x", paper=1.0, kind="guess")
