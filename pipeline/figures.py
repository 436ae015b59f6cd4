"""Figures of the report: generic plots of stored results, driven by conf/report/pages.yaml.

Each figure spec names its task (and optionally a study, a stored table, filters) and the
experiment that produces its rows (``experiment``, default the main job ``paper``). A figure
is drawn only if its selected rows can show something (``empty_reason``); otherwise the page
says why and which command produces the rows.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline import paths, store

MIN_STUDY_FRACTION = 0.5  # a sweep figure needs at least this share of its study's cases


def conf_dir() -> Path:
    """The config folder (the repository's conf/, or the copy shipped inside the package)."""
    return paths.CONF_DIR


@functools.cache
def study_case_ids(study: str, searchpath: tuple[str, ...] = ()) -> frozenset[str]:
    """Case ids a study defines (composed from conf/study/<study>.yaml and expanded).

    A case shared by several studies is stored once, under whichever study ran it first, so
    a figure selects "the rows of study X" by the cases X defines, not by the stored column.
    ``searchpath``: extra config folders (e.g. the tests' demo configs).
    """
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf, open_dict

    from pipeline.sweep import expand_all, studies_from_config, study_tasks

    overrides = [f"+study@studies.{study}={study}"]
    if searchpath:
        overrides.append("hydra.searchpath=[" + ",".join(
            f"file://{Path(p).resolve()}" for p in searchpath) + "]")
    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
        cfg = compose(config_name="config", overrides=overrides, return_hydra_config=True)
    choices = OmegaConf.to_container(cfg.hydra.runtime.choices)
    with open_dict(cfg):
        del cfg["hydra"]
    plain = OmegaConf.to_container(cfg, resolve=True)
    studies = studies_from_config(plain, None, {study: study}, study_tasks(choices))
    return frozenset(c.case_id for c in expand_all(studies))


def _select(df: pd.DataFrame, spec: Mapping[str, Any],
            searchpath: tuple[str, ...] = ()) -> pd.DataFrame:
    """Rows of a figure: optional study, status (default ok) and equality filters."""
    if "study" in spec and "case_id" in df:
        df = df[df["case_id"].isin(study_case_ids(spec["study"], searchpath))]
    if "label" in df:  # the case's label without its sub-grid suffix: "c[x=1]" -> "c"
        df = df.assign(label_base=df["label"].astype(str).str.replace(r"\[.*\]$", "",
                                                                      regex=True))
    status = spec.get("status", "ok")
    if status != "any" and "status" in df:
        df = df[df["status"].isin([status] if isinstance(status, str) else status)]
    for col, val in (spec.get("where") or {}).items():
        if col not in df:
            if df.empty:
                continue
            raise KeyError(f"figure {spec.get('name')}: no column {col!r}")
        vals = val if isinstance(val, list) else [val]
        if all(isinstance(v, float) for v in vals):
            mask = np.zeros(len(df), dtype=bool)
            for v in vals:
                mask |= np.isclose(df[col].astype(float), v, rtol=1e-9, atol=1e-15)
            df = df[mask]
        else:
            df = df[df[col].isin(vals)]
    return df


def load_rows(spec: Mapping[str, Any], results_root: str | Path) -> pd.DataFrame:
    """Stored rows of a figure's task (or of one of its tables, with each case's params)."""
    raw = (store.load_table(spec["task"], spec["table"], results_root) if spec.get("table")
           else store.load_results(spec["task"], results_root))
    if spec.get("table") and len(raw):  # each table row with its case's params and status
        parent = store.load_results(spec["task"], results_root)
        units = {**parent.attrs.get("units", {}), **raw.attrs.get("units", {})}
        raw = raw.merge(parent.drop(columns=[c for c in parent.columns
                                             if c in raw.columns and c != "case_id"]),
                        on="case_id", how="left")
        raw.attrs = {"units": units}
    return raw


def _has_recording(df: pd.DataFrame, spec: Mapping[str, Any], recordings_root: Path) -> bool:
    from pipeline.record import read_recording, recording_path

    names = spec["series"] if isinstance(spec["series"], list) else [spec["series"]]
    labels = spec.get("labels")
    rows = df if labels is None else df[df["label"].isin(labels)]
    for _, r in rows.iterrows():
        path = recording_path(r["task"], r["case_id"], recordings_root)
        if path.exists() and any(n in read_recording(path) for n in names):
            return True
    return False


def empty_reason(spec: Mapping[str, Any], raw: pd.DataFrame, df: pd.DataFrame,
                 recordings_root: str | Path, searchpath: tuple[str, ...] = ()) -> str | None:
    """Why a figure cannot show anything from its selected rows (None if it can)."""
    kind = spec.get("kind", "lines")
    if raw.empty:
        return f"no results of task {spec['task']} are stored"
    if spec.get("study") and "case_id" in raw:
        ids = study_case_ids(spec["study"], searchpath)
        n = int(raw["case_id"].isin(ids).sum()) if len(raw) else 0
        if n < MIN_STUDY_FRACTION * len(ids):
            return (f"only {n} of the {len(ids)} cases of study {spec['study']} are stored"
                    + (" (cases shared with another experiment)" if n else ""))
    if df.empty:
        return "no stored case matches its selection"
    if kind == "lines":
        ys = spec["y"] if isinstance(spec["y"], list) else [spec["y"]]
        groups = df.groupby(spec["hue"]) if spec.get("hue") else [(None, df)]
        most = max(g.dropna(subset=[spec["x"], *ys], how="all")[spec["x"]].nunique()
                   for _, g in groups)
        if most < 2:
            return "its selection has fewer than two points on every line"
    if kind == "heatmap" and (df[spec["x"]].nunique() < 2 or df[spec["y"]].nunique() < 2):
        return "its selection does not span two values on both axes"
    if kind in ("series", "path3d") and not _has_recording(df, spec, Path(recordings_root)):
        return "none of its cases has a stored recording with the series"
    return None


@dataclass(frozen=True)
class FigureOutcome:
    """A drawn figure (``path``) or why it was not drawn (``reason``, the command to run)."""

    name: str
    path: Path | None
    reason: str | None = None
    experiment: str = "paper"


FIGURE_KINDS = ("lines", "scatter", "bar", "heatmap", "series", "path3d")


def _label(df: pd.DataFrame, col: str, spec: Mapping[str, Any], axis: str) -> str:
    if spec.get(f"{axis}label"):
        return str(spec[f"{axis}label"])
    unit = df.attrs.get("units", {}).get(col, "")
    return f"{col} [{unit}]" if unit and unit != "1" else col


def _draw_lines(ax: Any, df: pd.DataFrame, spec: Mapping[str, Any]) -> None:
    x = spec["x"]
    ys = spec["y"] if isinstance(spec["y"], list) else [spec["y"]]
    xs, yscale = float(spec.get("xscale", 1.0)), float(spec.get("yscale", 1.0))
    groups = df.groupby(spec["hue"], sort=True) if spec.get("hue") else [(None, df)]
    marker = spec.get("marker", "")
    for key, g in groups:
        g = g.sort_values(x)
        for y in ys:
            name = y if key is None else (f"{spec['hue']}={key:.4g}" if isinstance(key, float)
                                          else f"{spec['hue']}={key}")
            if key is not None and len(ys) > 1:
                name = f"{y}, {name}"
            ax.plot(g[x] * xs, g[y] * yscale, marker=marker, label=name)
    ax.set_xlabel(_label(df, x, spec, "x"))
    ax.set_ylabel(_label(df, ys[0], spec, "y") if len(ys) == 1 or spec.get("ylabel")
                  else ", ".join(ys))
    if len(ys) > 1 or spec.get("hue"):
        ax.legend(fontsize="small")


def _draw_scatter(ax: Any, df: pd.DataFrame, spec: Mapping[str, Any]) -> None:
    x, y = spec["x"], spec["y"]
    xs, ys = float(spec.get("xscale", 1.0)), float(spec.get("yscale", 1.0))
    c = df[spec["hue"]] if spec.get("hue") else None
    sc = ax.scatter(df[x] * xs, df[y] * ys, c=c, s=18)
    if c is not None:
        ax.figure.colorbar(sc, ax=ax).set_label(spec["hue"])
    ax.set_xlabel(_label(df, x, spec, "x"))
    ax.set_ylabel(_label(df, y, spec, "y"))


def _draw_path3d(fig: Any, df: pd.DataFrame, spec: Mapping[str, Any],
                 recordings_root: Path) -> None:
    from pipeline.record import read_recording, recording_path

    ax = fig.add_subplot(projection="3d")
    labels = spec.get("labels")
    rows = df if labels is None else df[df["label"].isin(labels)]
    for _, r in rows.iterrows():
        path = recording_path(r["task"], r["case_id"], recordings_root)
        rec = read_recording(path) if path.exists() else {}
        if spec["series"] not in rec:
            continue
        d = rec[spec["series"]]
        tl = next(k for k in d if k != "values")
        xyz = d["values"][d[tl].argsort()] * float(spec.get("scale", 1.0))
        ax.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], label=str(r["label"]))
        ax.scatter(*xyz[0], marker="o", s=12)
    names = spec.get("axes", ["x", "y", "z"])
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    ax.set_zlabel(names[2])
    ax.legend(fontsize="x-small")


def _aggregate(g: pd.DataFrame, y: str, agg: str) -> float:
    if agg == "ok_rate":
        return float((g["status"] == "ok").mean())
    if agg == "count":
        return float(len(g))
    return float(getattr(g[y], agg)())


def _draw_bar(ax: Any, df: pd.DataFrame, spec: Mapping[str, Any]) -> None:
    x, y, agg = spec["x"], spec.get("y", "status"), spec.get("agg", "mean")
    keys = sorted(df[x].unique())
    vals = [_aggregate(df[df[x] == k], y, agg) for k in keys]
    ax.bar([str(k) for k in keys], vals)
    for i, v in enumerate(vals):
        ax.annotate(f"{v:.3g}", (i, v), ha="center", va="bottom", fontsize="small")
    ax.set_xlabel(x)
    ax.set_ylabel(spec.get("ylabel") or f"{agg}({y})")


def _draw_heatmap(ax: Any, df: pd.DataFrame, spec: Mapping[str, Any]) -> None:
    x, y, v = spec["x"], spec["y"], spec["value"]
    if v == "ok_rate":  # fraction of cases with status ok in each cell
        df = df.assign(ok_rate=(df["status"] == "ok").astype(float))
    pv = df.pivot_table(index=y, columns=x, values=v, aggfunc=spec.get("agg", "mean"))
    if spec.get("vlog10"):
        pv = np.log10(pv.astype(float))
    xs, ys = float(spec.get("xscale", 1.0)), float(spec.get("yscale", 1.0))
    im = ax.pcolormesh(pv.columns.astype(float) * xs, pv.index.astype(float) * ys,
                       pv.values * float(spec.get("vscale", 1.0)), shading="nearest")
    if "contour" in spec:  # e.g. the zero-margin line of a regulation map
        cs = ax.contour(pv.columns.astype(float) * xs, pv.index.astype(float) * ys,
                        pv.values, levels=[float(spec["contour"])], colors="k")
        ax.clabel(cs, fmt=lambda v: f"{v:g}", fontsize="small")
    cb = ax.figure.colorbar(im, ax=ax)
    cb.set_label(spec.get("vlabel") or _label(df, v, {}, "v"))
    ax.set_xlabel(_label(df, x, spec, "x"))
    ax.set_ylabel(_label(df, y, spec, "y"))


def _draw_series(fig: Any, df: pd.DataFrame, spec: Mapping[str, Any],
                 recordings_root: Path) -> None:
    """Time histories of labelled cases: one colour per case, one line style per component."""
    import re

    from pipeline.record import read_recording, recording_path

    names = spec["series"] if isinstance(spec["series"], list) else [spec["series"]]
    labels = spec.get("labels")
    rows = df if labels is None else df[df["label"].isin(labels)]
    if labels is not None:
        order = {lb: i for i, lb in enumerate(labels)}
        rows = rows.assign(_o=rows["label"].map(order)).sort_values("_o")
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    scale = spec.get("scale", {})
    styles = ["-", "--", ":", "-.", (0, (5, 1, 1, 1)), (0, (1, 3))]
    comp: dict[str, list[str]] = {}
    single = len(rows) == 1
    for ci, (_, r) in enumerate(rows.iterrows()):
        path = recording_path(r["task"], r["case_id"], recordings_root)
        rec = read_recording(path) if path.exists() else {}
        color = f"C{ci % 10}"
        for ax, name in zip(axes, names, strict=True):
            if name not in rec:
                continue
            d = rec[name]
            tl = next(k for k in d if k not in ("values", "names"))
            order_t = d[tl].argsort()
            vals = d["values"][order_t] * float(scale.get(name, 1.0))
            vals = vals.reshape(len(order_t), -1)
            comp[name] = [str(n) for n in d.get("names", [name.split("/")[-1]])]
            for j in range(vals.shape[1]):
                if single:  # one case: a colour per component, each named in the legend
                    ax.plot(d[tl][order_t], vals[:, j], color=f"C{j % 10}", lw=1.2,
                            label=re.sub(r" \[.*\]$", "", comp[name][j])
                            if j < len(comp[name]) else None)
                else:
                    ax.plot(d[tl][order_t], vals[:, j], color=color, lw=1.2,
                            ls=styles[j % len(styles)],
                            label=str(r["label"]) if j == 0 else None)
            ax.set_xlabel("t [s]" if tl == "t" else tl)
    for ax, name in zip(axes, names, strict=True):
        parts = comp.get(name, [name])
        units = {m.group(1) for p in parts if (m := re.search(r"\[(.*)\]$", p))}
        bare = [re.sub(r" \[.*\]$", "", p) for p in parts]
        default = ", ".join(bare) + (f" [{units.pop()}]" if len(units) == 1 else "")
        ax.set_ylabel((spec.get("ylabels") or {}).get(name, default), fontsize="small")
        if single:
            ax.set_title(name, fontsize="small")
            if len(parts) > 1:
                ax.legend(fontsize="x-small", ncol=min(len(parts), 5))
        elif len(parts) > 1:
            ax.set_title(name + ": " + ", ".join(
                f"{b} {'solid' if j == 0 else ['dashed', 'dotted', 'dash-dot'][(j - 1) % 3]}"
                for j, b in enumerate(bare)), fontsize="small")
        else:
            ax.set_title(name, fontsize="small")
        ylog = spec.get("ylog")
        if ylog is True or (isinstance(ylog, list) and name in ylog):  # spans decades
            ax.set_yscale("symlog", linthresh=float(spec.get("linthresh", 1e-3)))
        ax.grid(True, alpha=0.3)
    if not single and axes[0].get_legend_handles_labels()[0]:
        axes[0].legend(fontsize="x-small", ncol=2)




def plan_figure(spec: Mapping[str, Any], results_root: str | Path,
                recordings_root: str | Path,
                searchpath: tuple[str, ...] = ()) -> tuple[pd.DataFrame, str | None]:
    """Selected rows of a figure and why it cannot be drawn from them (None if it can)."""
    kind = spec.get("kind", "lines")
    if kind not in FIGURE_KINDS:
        raise ValueError(f"figure {spec.get('name')}: kind {kind!r} not in {FIGURE_KINDS}")
    raw = load_rows(spec, results_root)
    df = _select(raw, spec, searchpath)
    return df, empty_reason(spec, raw, df, recordings_root, searchpath)


def _render(spec: Mapping[str, Any], df: pd.DataFrame, recordings_root: str | Path,
            path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kind = spec.get("kind", "lines")
    size = spec.get("size", [7.0, 4.5 if kind != "series" else 2.2 * (
        len(spec["series"]) if isinstance(spec["series"], list) else 1) + 1.0])
    fig = plt.figure(figsize=tuple(size), dpi=110)
    if kind == "series":
        _draw_series(fig, df, spec, Path(recordings_root))
    elif kind == "path3d":
        _draw_path3d(fig, df, spec, Path(recordings_root))
    else:
        ax = fig.add_subplot()
        {"lines": _draw_lines, "scatter": _draw_scatter, "bar": _draw_bar,
         "heatmap": _draw_heatmap}[kind](ax, df, spec)
        if spec.get("logy") and kind in ("lines", "scatter"):  # symlog: zeros allowed
            ax.set_yscale("symlog", linthresh=float(spec.get("linthresh", 1e-10)))
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path


def make_figure(spec: Mapping[str, Any], results_root: str | Path,
                recordings_root: str | Path, path: Path,
                searchpath: tuple[str, ...] = ()) -> FigureOutcome:
    """Draw one figure to ``path``, or say why not (no PNG is written then)."""
    df, reason = plan_figure(spec, results_root, recordings_root, searchpath)
    exp = str(spec.get("experiment", "paper"))
    if reason is not None:
        if path.exists():  # a stale PNG of an earlier run would contradict the note
            path.unlink()
        return FigureOutcome(str(spec["name"]), None, reason, exp)
    return FigureOutcome(str(spec["name"]), _render(spec, df, recordings_root, path), None, exp)


def draw_figure(spec: Mapping[str, Any], results_root: str | Path,
                recordings_root: str | Path, path: Path) -> Path | None:
    """Draw one figure spec to a PNG; None if its selected rows cannot show anything."""
    return make_figure(spec, results_root, recordings_root, path).path


def check_figure_specs(pages: Mapping[str, Mapping[str, Any]],
                       experiments: Sequence[str] | None = None) -> None:
    """Every figure has a name and a known kind (and, if given, a known experiment)."""
    for key, page in pages.items():
        for spec in page.get("figures") or []:
            where = f"page {key!r}, figure {spec.get('name')!r}"
            if not spec.get("name") or not spec.get("task"):
                raise ValueError(f"{where}: 'name' and 'task' are required")
            if spec.get("kind", "lines") not in FIGURE_KINDS:
                raise ValueError(f"{where}: kind {spec.get('kind')!r} not in {FIGURE_KINDS}")
            exp = spec.get("experiment", "paper")
            if experiments is not None and exp not in experiments:
                raise ValueError(f"{where}: experiment {exp!r} not in {sorted(experiments)}")
