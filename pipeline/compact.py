"""``python -m pipeline compact``: merge the small parts of each dataset into large ones.

Every dataset (``results/<task>/v<version>/``, ``tables/<task>/<table>/v<version>/``,
``series/<task>/v<version>/``) is compacted on its own. Runs of consecutive small parts (in
name order, so row order is kept) become one merged part each, with every row of its sources
(older runs of a case included: nothing is dropped) and the same schema. The merged part is
named after its first source (``<first>-m<token>.parquet`` sorts just before it), and its
metadata lists its sources (``compacted_from``).

How it is made safe (the guarantee, exactly):

0. One compaction of a dataset runs at a time: each holds the dataset's compaction lock
   (``.v<version>.compaction.lock``, released when its process dies) from its first step
   to its last; ``compact`` waits for it, the end of a run (``compact_min_parts``) skips
   the dataset. So the recovery below only ever sees compactions that died.
1. The merged parts are written in a hidden folder beside the dataset, ``.v<version>.compact-
   <token>/`` (fsynced), with hard links to every part that is not merged, and a journal
   beside it (``.v<version>.compact-<token>.json``) names the merged parts and their
   sources. Readers ignore hidden names.
2. Under an exclusive lock (``.v<version>.lock``; writers hold it shared while they rename a
   new part in), the parts written meanwhile are linked in too, and the new folder and the
   dataset folder are exchanged in one atomic ``renameat2(RENAME_EXCHANGE)``; then the old
   folder (now under the hidden name) is removed.

- A plain Parquet reader of the folder (``pd.read_parquet``, pyarrow, duckdb, polars) lists
  either the old parts or the new ones, never both, so it never sees a case twice or missing;
  one that listed the folder just before the exchange and opens a merged-away part after it
  fails with FileNotFoundError (read again) instead of returning a wrong answer.
- mechsweep's readers (``load_results``, ``load_table``, ``load_series``, resume) re-list and
  read again when a listed part is gone, and skip a part whose rows a merged part they also
  read holds (``compacted_from``), so they always see every stored row exactly once.
- A crash (or power loss) at any point loses nothing: before the exchange the dataset folder
  is untouched (the hidden folder is garbage); after it the dataset folder is complete and
  the hidden one holds the old parts. The next ``compact`` of that dataset finds the journal:
  if the dataset holds the merged parts it moves any part only the old folder has into the
  dataset, then removes the old folder; otherwise it removes the unfinished new one.
- Where the file system cannot exchange two folders (not Linux, some network file systems),
  the merged parts are renamed into the dataset and then their sources removed: mechsweep's
  readers are still exact (``compacted_from``), but for that moment a plain reader may see
  the merged cases twice (never missing). The command says when it used this fallback.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import errno
import json
import os
import secrets
import shutil
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from pipeline import store

TARGET_BYTES = 128 * 2**20  # a merged part grows to about this size (bytes on disk)
# a part below this size costs more to open (file open, footer of every column) than to read
# its data: what the end of a run counts (compact_min_parts) before it compacts a dataset
AUTO_SMALL_BYTES = 2**20


@dataclass
class Compacted:
    """What compacting one dataset did: parts before and after, and how it committed."""

    dataset: Path
    parts_before: int
    parts_after: int
    rows: int
    exchanged: bool = True


# ---------------------------------------------------------------- the exchange

_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def exchange(a: Path, b: Path) -> None:
    """Swap two paths atomically (Linux renameat2 RENAME_EXCHANGE); OSError if unsupported."""
    libc = ctypes.CDLL(None, use_errno=True)
    fn = getattr(libc, "renameat2", None)
    if fn is None:
        raise OSError(errno.ENOSYS, "renameat2 not available")
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) != 0:
        e = ctypes.get_errno()
        raise OSError(e, os.strerror(e))


# ---------------------------------------------------------------- planning and merging

def _groups(parts: Sequence[Path], target: int) -> list[list[Path]]:
    """Runs of consecutive parts smaller than ``target`` bytes, each run at most about
    ``target`` in all; runs of one part are left alone."""
    groups: list[list[Path]] = []
    run: list[Path] = []
    size = 0
    for p in parts:
        n = p.stat().st_size
        if n >= target or (run and size + n > target):
            if len(run) > 1:
                groups.append(run)
            run, size = [], 0
            if n >= target:
                continue
        run.append(p)
        size += n
    if len(run) > 1:
        groups.append(run)
    return groups


def _merged_name(first: Path) -> str:
    return f"{first.name.removesuffix('.parquet')}-m{secrets.token_hex(4)}.parquet"


MERGE_ROWS = 131072  # rows a merge holds in memory at most (plus one source part)


def _merge(group: Sequence[Path], dest: Path) -> int:
    """Write the rows of ``group`` (in order) as one part ``dest`` (fsynced); its rows.

    Streams: the sources are read one at a time and written in row groups of about
    MERGE_ROWS rows, so memory stays at one row group whatever the group's size. The
    schema is the sources' unified one (a column missing from a source is null there) with
    the last source's metadata; units and roles are merged over all of them."""
    schemas = [pq.read_schema(p) for p in group]
    meta = store._meta(schemas[-1])
    for sc in schemas[:-1]:
        m = store._meta(sc)
        meta.setdefault("units", {}).update({**m.get("units", {}), **meta.get("units", {})})
        meta.setdefault("roles", {}).update({**m.get("roles", {}), **meta.get("roles", {})})
    prov = []
    for sc in schemas:
        p = {k: v for k, v in store._meta(sc).get("provenance", {}).items()
             if k != "written_at"}
        if p not in prov:
            prov.append(p)
    unified = pa.unify_schemas(schemas, promote_options="default")
    md = dict(schemas[-1].metadata or {})
    md[store.META_KEY] = json.dumps({**meta, "compacted_from": [p.name for p in group],
                                     "compacted_provenance": prov}).encode()
    unified = unified.with_metadata(md)
    series = unified.names == [f[0] for f in store.SERIES_FIELDS]
    rows = 0
    with open(dest, "wb") as f:
        with pq.ParquetWriter(f, unified, **(store.SERIES_WRITE if series else {})) as w:
            buf: list[pa.Table] = []
            held = 0
            for p in group:
                t = _conform(pq.read_table(p), unified)
                buf.append(t)
                held += t.num_rows
                if held >= MERGE_ROWS:
                    w.write_table(pa.concat_tables(buf))
                    rows += held
                    buf, held = [], 0
            if buf or rows == 0:
                w.write_table(pa.concat_tables(buf) if buf else unified.empty_table())
                rows += held
        f.flush()
        os.fsync(f.fileno())
    return rows


def _conform(t: pa.Table, schema: pa.Schema) -> pa.Table:
    """``t`` with the columns of ``schema`` in its order and types (null where missing)."""
    if t.schema.equals(schema, check_metadata=False):
        return t.replace_schema_metadata(schema.metadata)
    have = dict(zip(t.column_names, t.columns, strict=True))
    cols = [have[f.name].cast(f.type) if f.name in have else pa.nulls(t.num_rows, f.type)
            for f in schema]
    return pa.Table.from_arrays(cols, schema=schema)


# ---------------------------------------------------------------- recovery

def _leftovers(d: Path) -> list[Path]:
    """Journals and folders of unfinished compactions of ``d`` (one name stem each)."""
    stems = {p.name.removesuffix(".json") for p in d.parent.glob(f".{d.name}.compact-*")}
    return [d.parent / s for s in sorted(stems)]


def recover(d: Path) -> None:
    """Finish or undo a compaction of dataset ``d`` that was interrupted (see module doc)."""
    for left in _leftovers(d):
        journal = left.with_name(left.name + ".json")
        try:
            merged: dict[str, list[str]] = json.loads(journal.read_text())["merged"]
        except (OSError, ValueError, KeyError):
            merged = {}  # no journal yet: nothing was committed, the folder is garbage
        present = {m for m in merged if (d / m).exists()}
        for m in present:  # a merged part is in: the parts it holds go (fallback mode)
            for s in merged[m]:
                (d / s).unlink(missing_ok=True)
        if merged and present == set(merged) and left.is_dir():
            # exchanged: ``left`` holds the old parts; keep any that only it has
            sources = {s for srcs in merged.values() for s in srcs}
            for p in store._parts_in(left):
                if p.name not in sources and p.name not in merged \
                        and not (d / p.name).exists():
                    os.replace(p, d / p.name)
        if d.is_dir():
            store._fsync_dir(d)
        shutil.rmtree(left, ignore_errors=True)
        journal.unlink(missing_ok=True)
        store._fsync_dir(d.parent)


# ---------------------------------------------------------------- one dataset

class BusyError(Exception):
    """Another process is compacting the dataset (with ``wait=False``)."""


def compaction_lock_path(d: Path) -> Path:
    """The lock a compaction of dataset ``d`` holds from its first step to its last."""
    return d.parent / f".{d.name}.compaction.lock"


@contextlib.contextmanager
def _compacting(d: Path, wait: bool) -> Iterator[None]:
    """Hold ``d``'s compaction lock (exclusive), so that one compaction at a time works on
    ``d`` and :func:`recover` never takes a running compaction for an interrupted one (the
    lock dies with its process). ``wait=False``: BusyError if it is held."""
    with contextlib.ExitStack() as stack:
        try:
            stack.enter_context(store.locked(d, exclusive=True, path=compaction_lock_path(d),
                                             wait=wait))
        except BlockingIOError as exc:
            raise BusyError(f"{d}: another process is compacting it") from exc
        yield


def label(d: Path) -> str:
    """Dataset folder ``d`` named from its kind's folder on: results/<task>/v<version>,
    tables/<task>/<table>/v<version> or series/<task>/v<version>."""
    for i, parent in enumerate(d.parents):
        if parent.name in ("results", "tables", "series"):
            return "/".join(d.parts[-(i + 2):])
    return str(d)


def small_parts(d: Path, below: int | None = None) -> int:
    """How many parts of dataset ``d`` are smaller than ``below`` bytes (default
    AUTO_SMALL_BYTES)."""
    below = AUTO_SMALL_BYTES if below is None else below
    n = 0
    for p in store._parts_in(d):
        with contextlib.suppress(FileNotFoundError):  # merged away meanwhile
            n += p.stat().st_size < below
    return n


def compact_dataset(d: Path, target_bytes: int = TARGET_BYTES, wait: bool = True) -> Compacted:
    """Merge the small parts of dataset folder ``d`` (see the module doc for the guarantee).
    One compaction of ``d`` runs at a time: with ``wait`` (the command) this one waits for
    the other, without it (the end of a run) BusyError is raised."""
    with _compacting(d, wait):
        return _compact_dataset(d, target_bytes)


def _compact_dataset(d: Path, target_bytes: int) -> Compacted:
    recover(d)
    parts = store._parts_in(d)
    groups = _groups(parts, target_bytes)
    if not groups:
        return Compacted(d, len(parts), len(parts), 0)
    new = d.parent / f".{d.name}.compact-{secrets.token_hex(6)}"
    new.mkdir()
    merged: dict[str, list[str]] = {}
    rows = 0
    try:
        for g in groups:
            name = _merged_name(g[0])
            rows += _merge(g, new / name)
            merged[name] = [p.name for p in g]
        journal = new.with_name(new.name + ".json")
        _write_json(journal, {"dataset": d.name, "merged": merged})
        store._fsync_dir(d.parent)
        sources = {s for srcs in merged.values() for s in srcs}
        exchanged = True
        with store.locked(d, exclusive=True):
            now = {p.name for p in store._parts_in(d)}
            if not sources <= now:  # a source was moved away meanwhile: leave it all be
                raise _AbortError
            for name in sorted(now - sources):  # unmerged parts, new ones included
                os.link(d / name, new / name)
            store._fsync_dir(new)
            try:
                exchange(new, d)
            except OSError:
                exchanged = False
                for name in merged:  # fallback: merged parts in, then their sources out
                    os.replace(new / name, d / name)
                store._fsync_dir(d)
                for s in sorted(sources):
                    (d / s).unlink(missing_ok=True)
                store._fsync_dir(d)
            store._fsync_dir(d.parent)
        shutil.rmtree(new, ignore_errors=True)  # the old parts (or the emptied build)
        journal.unlink(missing_ok=True)
    except _AbortError:
        shutil.rmtree(new, ignore_errors=True)
        new.with_name(new.name + ".json").unlink(missing_ok=True)
        return Compacted(d, len(parts), len(parts), 0)
    after = len(store._parts_in(d))
    return Compacted(d, len(parts), after, rows, exchanged)


class _AbortError(Exception):
    pass


def _write_json(path: Path, obj: object) -> None:
    with open(path, "w") as f:
        json.dump(obj, f)
        f.flush()
        os.fsync(f.fileno())


# ---------------------------------------------------------------- every dataset

def datasets(results_root: Path, task: str | None = None) -> list[Path]:
    """Every dataset folder (results, tables, series) of one task or of all tasks."""
    out: list[Path] = []
    for kind, depth in (("results", 1), ("tables", 2), ("series", 1)):
        base = store._kind_root(results_root, kind)
        if not base.is_dir():
            continue
        tasks = [base / task] if task else sorted(p for p in base.iterdir() if p.is_dir())
        for t in tasks:
            tops = [t] if depth == 1 else sorted(p for p in t.iterdir() if p.is_dir()) \
                if t.is_dir() else []
            for top in tops:
                out += store._versions(top)
    return out


def compact(results_root: str | Path = store.DEFAULT_ROOT, task: str | None = None,
            target_bytes: int = TARGET_BYTES) -> list[Compacted]:
    """Compact every dataset of ``task`` (or of every task) below ``results_root``."""
    return [compact_dataset(d, target_bytes) for d in datasets(Path(results_root), task)]


def main(argv: list[str]) -> int:
    """``python -m pipeline compact [--task T] [--output-dir D] [--target-mb M]``."""
    ap = argparse.ArgumentParser(prog="python -m pipeline compact",
                                 description="Merge the small part files of each dataset "
                                 "(results, tables, series) into large ones, atomically.")
    ap.add_argument("--task", help="only this task (default: every task)")
    ap.add_argument("--output-dir", default="outputs",
                    help="the output folder holding results/, tables/, series/ "
                    "(default: outputs)")
    ap.add_argument("--target-mb", type=float, default=TARGET_BYTES / 2**20,
                    help="size a merged part grows to, MB (default: 128)")
    a = ap.parse_args(argv)
    if not a.target_mb > 0:
        print(f"mechsweep compact: error: --target-mb = {a.target_mb}: must be > 0",
              file=sys.stderr)
        return 2
    root = Path(a.output_dir) / "results"
    if a.task and not any(store._kind_root(root, k).joinpath(a.task).is_dir()
                          for k in ("results", "tables", "series")):
        print(f"mechsweep compact: error: no stored datasets of task {a.task!r} under "
              f"{a.output_dir}", file=sys.stderr)
        return 2
    done = compact(root, a.task, int(a.target_mb * 2**20))
    for c in done:
        how = "" if c.exchanged or c.parts_before == c.parts_after else \
            " (no atomic folder exchange here: parts renamed in, then sources removed)"
        print(f"{c.dataset}: {c.parts_before} -> {c.parts_after} part(s){how}")
    if not done:
        print(f"nothing to compact under {a.output_dir}")
    return 0
