"""The static HTML page of a report (no external resources; paths relative to the page)."""

from __future__ import annotations

import html
import json
import math
import platform
from collections.abc import Callable
from pathlib import Path
from typing import Any
from urllib.parse import quote

from bipedlab._errors import ConfigError
from bipedlab.report._collect import Contents, collect, flatten
from bipedlab.report._heatmaps import HeatMap, sweep_curves, sweep_heatmaps

PAGE_NAME = "report.html"
_MAX_ROWS = 500
_VERSION_KEYS = ("bipedlab", "numpy", "mujoco", "dask", "python")

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:2rem auto;
max-width:72rem;padding:0 1rem;color:#1d1d1f;line-height:1.4}
h1{font-size:1.6rem}h2{font-size:1.25rem;margin-top:2rem;border-bottom:1px solid #ddd}
table{border-collapse:collapse;font-size:.85rem;margin:.5rem 0}
th,td{border:1px solid #ccc;padding:.2rem .5rem;text-align:left;vertical-align:top}
th{background:#f2f2f2}td.num{text-align:right;font-variant-numeric:tabular-nums}
.scroll{max-height:32rem;overflow:auto}
figure{display:inline-block;margin:.5rem;vertical-align:top;max-width:100%}
figure img,figure video{max-width:100%;height:auto;border:1px solid #ddd}
figcaption{font-size:.8rem;color:#555;max-width:34rem}
pre{background:#f6f6f6;padding:.75rem;overflow:auto;font-size:.8rem}
#media-warning{display:none;background:#fee;border:1px solid #c00;padding:.5rem}
"""

# Checks that every image and video resolved; sets data-media-status on <body> ("ok" or
# "broken", with data-media-broken listing the sources) and shows a warning if any did not.
_JS = """
(function () {
  "use strict";
  function videoReady(v) {
    return new Promise(function (resolve) {
      if (v.error) { resolve(false); return; }
      if (v.readyState >= 2) { resolve(true); return; }
      var done = false;
      function finish(ok) { if (!done) { done = true; resolve(ok); } }
      v.addEventListener("loadeddata", function () { finish(true); });  // first frame decoded
      v.addEventListener("error", function () { finish(false); }, true);
      var src = v.querySelector("source");
      if (src) { src.addEventListener("error", function () { finish(false); }); }
      setTimeout(function () { finish(v.readyState >= 2 && !v.error); }, 8000);
    });
  }
  window.addEventListener("load", function () {
    var broken = [];
    Array.prototype.forEach.call(document.images, function (img) {
      if (!(img.complete && img.naturalWidth > 0)) { broken.push(img.getAttribute("src")); }
    });
    var videos = Array.prototype.slice.call(document.querySelectorAll("video"));
    Promise.all(videos.map(videoReady)).then(function (oks) {
      oks.forEach(function (ok, i) {
        if (!ok) { broken.push(videos[i].currentSrc || videos[i].getAttribute("src")); }
      });
      var count = document.images.length + videos.length;
      document.body.setAttribute("data-media-count", String(count));
      document.body.setAttribute("data-media-broken", broken.join(" "));
      document.body.setAttribute("data-media-status", broken.length ? "broken" : "ok");
      if (broken.length) {
        var w = document.getElementById("media-warning");
        w.textContent = broken.length + " figure(s) or video(s) did not load: " + broken.join(", ");
        w.style.display = "block";
      }
    });
  });
})();
"""


def _e(x: Any) -> str:
    return html.escape(str(x), quote=True)


def _href(rel: Path) -> str:
    return quote(rel.as_posix())


def _cell(v: Any) -> str:
    if isinstance(v, float):
        if math.isnan(v):
            return '<td class="num"></td>'
        return f'<td class="num">{v:.6g}</td>'
    if isinstance(v, bool) or v is None:
        return f"<td>{'' if v is None else _e(v)}</td>"
    if isinstance(v, int):
        return f'<td class="num">{v}</td>'
    if isinstance(v, list):
        return f"<td>{_e(json.dumps(v)[:300])}</td>"
    return f"<td>{_e(v)}</td>"


def _kv_table(pairs: list[tuple[str, Any]]) -> str:
    rows = "".join(f"<tr><th>{_e(k)}</th>{_cell(v)}</tr>" for k, v in pairs)
    return f"<table>{rows}</table>"


def _df_table(df: Any, *, max_rows: int = _MAX_ROWS) -> str:
    import numpy as np

    shown = df.head(max_rows)
    head = "".join(f"<th>{_e(c)}</th>" for c in shown.columns)
    body = []
    for row in shown.itertuples(index=False, name=None):
        cells = []
        for v in row:
            if isinstance(v, np.generic):
                v = v.item()
            cells.append(_cell(v))
        body.append("<tr>" + "".join(cells) + "</tr>")
    note = ""
    if len(df) > max_rows:
        note = f"<p>First {max_rows} of {len(df)} rows.</p>"
    return f'{note}<div class="scroll"><table><tr>{head}</tr>{"".join(body)}</table></div>'


def _versions_now() -> dict[str, str]:
    from importlib import metadata

    import bipedlab

    out = {"bipedlab": bipedlab.__version__, "python": platform.python_version()}
    for pkg in ("numpy", "mujoco", "dask"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = "not installed"
    return {k: out[k] for k in _VERSION_KEYS}


def _recorded_versions(c: Contents) -> tuple[str, dict[str, Any]] | None:
    if c.sweep_manifest and isinstance(c.sweep_manifest.get("versions"), dict):
        return "manifest.json", c.sweep_manifest["versions"]
    for rel, data in c.metrics:
        if isinstance(data, dict) and isinstance(data.get("versions"), dict):
            return rel.as_posix(), data["versions"]
    return None


def _figure(rel: Path, caption: str) -> str:
    return (
        f'<figure><img src="{_href(rel)}" alt="{_e(caption)}" loading="eager">'
        f"<figcaption>{_e(caption)}</figcaption></figure>"
    )


def _video(rel: Path) -> str:
    mime = "video/mp4" if rel.suffix.lower() == ".mp4" else "video/webm"
    return (
        f'<figure><video controls preload="auto" width="640">'
        f'<source src="{_href(rel)}" type="{mime}"></video>'
        f"<figcaption>{_e(rel.as_posix())}</figcaption></figure>"
    )


def _table_file(root: Path, rel: Path, skipped: list[tuple[Path, str]]) -> str:
    import pandas as pd

    try:
        if rel.suffix.lower() == ".parquet":
            df = pd.read_parquet(root / rel)
        else:
            df = pd.read_csv(root / rel)
    except Exception as exc:  # noqa: BLE001 - an unreadable data file is reported, not fatal
        why = f"unreadable ({type(exc).__name__}: {exc})".splitlines()[0]
        skipped.append((rel, why))
        return f"<p>{_e(rel.as_posix())}: {_e(why)}</p>"
    return f"<h3>{_e(rel.as_posix())}</h3>{_df_table(df, max_rows=50)}"


def _readable_rows(c: Contents) -> Any:
    """The sweep's rows from the part files that can be read; the others go to ``c.skipped``."""
    import pandas as pd

    from bipedlab.sweep import part_files

    frames = []
    for p in part_files(c.root):
        try:
            frames.append(pd.read_parquet(p))
        except Exception as exc:  # noqa: BLE001 - an unreadable part file is skipped, not fatal
            why = f"unreadable ({type(exc).__name__}: {exc})".splitlines()[0]
            c.skipped.append((p.relative_to(c.root), why))
    if not frames:
        return pd.DataFrame(columns=["task_id", "status"])
    df = pd.concat(frames, ignore_index=True)
    return df.sort_values("task_id", kind="stable").reset_index(drop=True)


def _sweep_sections(c: Contents, out_dir: Path) -> tuple[list[str], list[HeatMap]]:
    from bipedlab.sweep import load_results

    m = c.sweep_manifest or {}
    try:
        df = load_results(c.root)
    except ConfigError:  # a part file cannot be read: show the rows of the others
        df = _readable_rows(c)
    swept = [str(s) for s in m.get("swept", [])]
    parts = []
    info = [
        ("task", m.get("task")),
        ("design", m.get("design")),
        ("seed", m.get("seed")),
        ("repeats", m.get("repeats")),
        ("tasks in sweep", m.get("n_tasks")),
        ("tasks recorded", len(df)),
        ("swept parameters", ", ".join(swept)),
        ("created", m.get("created")),
    ]
    info += [(f"fixed.{k}", v) for k, v in (m.get("fixed") or {}).items()]
    parts.append(f"<h2>Sweep</h2><p>{_e(m.get('description', ''))}</p>{_kv_table(info)}")
    if len(df):
        counts = df["status"].value_counts()
        parts.append("<h3>Status</h3>" + _kv_table([(str(k), int(v)) for k, v in counts.items()]))
        metric_cols = [col for col in df.columns if col.startswith("metric.")]
        numeric = df[metric_cols].select_dtypes("number") if metric_cols else None
        if numeric is not None and numeric.shape[1]:
            stats = numeric.describe().T[["count", "mean", "std", "min", "max"]]
            stats.insert(0, "metric", stats.index)
            parts.append("<h3>Metrics over all tasks</h3>" + _df_table(stats))
    maps = sweep_heatmaps(df, swept, out_dir) + sweep_curves(df, swept, out_dir)
    if maps:
        parts.append(
            "<h2>Heat maps</h2>"
            if any(h.y for h in maps)
            else "<h2>Metrics against the parameter</h2>"
        )
        parts.append("".join(_figure(h.path, h.caption) for h in maps))
    if len(df):
        parts.append(f"<h2>Results ({len(df)} tasks)</h2>" + _df_table(df))
    return parts, maps


def build_report(
    directory: str | Path,
    *,
    title: str | None = None,
    on_skip: Callable[[Path, str], None] | None = None,
) -> Path:
    """Write ``report.html`` (and its heat-map PNGs) into an experiment or sweep directory.

    The page shows the figures (PNG, SVG, JPEG), the videos (MP4, WebM), the metrics tables
    (``metrics.json``, ``summary.json``, Parquet/CSV data), for a sweep the status counts, metric
    statistics, heat maps of the metrics over pairs of swept parameters and the result rows, the
    configuration files and the versions used. It references files by relative paths, so the
    directory can be moved or served as it is. Files that look like inputs but cannot be used (a
    corrupt ``metrics.json``, an unreadable data file) are left out, listed on the page under
    "Skipped files" and passed to ``on_skip``.

    Args:
        directory: The directory (e.g. ``results/<sweep>`` or an experiment's output).
        title: Page title; default: the directory's name.
        on_skip: Called with ``(path relative to the directory, reason)`` for each skipped file.

    Returns:
        The path of the page written.

    Raises:
        ConfigError: If ``directory`` is not a directory, or nothing usable is in it (the
            message names the skipped files).
    """
    root = Path(directory)
    if not root.is_dir():
        raise ConfigError(str(root), None, "not a directory")
    c = collect(root)
    if not (c.sweep_manifest or c.figures or c.videos or c.metrics):
        if c.skipped:
            raise ConfigError(
                str(root),
                None,
                "nothing usable to report; skipped "
                + "; ".join(f"{r.as_posix()}: {why}" for r, why in c.skipped),
            )
        raise ConfigError(
            str(root),
            None,
            "nothing to report: no sweep manifest, figures, videos "
            "or metrics.json/summary.json (is this an experiment or sweep directory?)",
        )
    title = title or root.resolve().name
    kind = "sweep" if c.sweep_manifest else "experiment"
    body: list[str] = [
        f"<h1>{_e(title)}</h1>",
        f"<p>{kind} directory <code>{_e(root)}</code></p>",
        '<div id="media-warning" role="alert"></div>',
    ]
    if c.sweep_manifest:
        parts, _ = _sweep_sections(c, root)
        body += parts
    if c.metrics:
        body.append("<h2>Metrics</h2>")
        for rel, data in c.metrics:
            pairs = [(k, v) for k, v in flatten(data) if not k.startswith("versions.")]
            body.append(f"<h3>{_e(rel.as_posix())}</h3>{_kv_table(pairs)}")
    if c.figures:
        body.append("<h2>Figures</h2>" + "".join(_figure(f, f.as_posix()) for f in c.figures))
    if c.videos:
        body.append("<h2>Video</h2>" + "".join(_video(v) for v in c.videos))
    if c.tables:
        body.append("<h2>Data</h2>" + "".join(_table_file(root, t, c.skipped) for t in c.tables))
    if c.configs:
        body.append("<h2>Configuration</h2>")
        body += [f"<h3>{_e(r.as_posix())}</h3><pre>{_e(t)}</pre>" for r, t in c.configs]
    if c.skipped:
        body.append("<h2>Skipped files</h2>")
        body.append(_kv_table([(r.as_posix(), why) for r, why in c.skipped]))
    body.append("<h2>Versions</h2>")
    rec = _recorded_versions(c)
    if rec is not None:
        src, vers = rec
        body.append(f"<h3>Used for the results (from {_e(src)})</h3>")
        body.append(
            _kv_table(
                [(k, vers.get(k, "not recorded")) for k in _VERSION_KEYS]
                + [(k, v) for k, v in vers.items() if k not in _VERSION_KEYS]
            )
        )
    body.append("<h3>Used to build this report</h3>")
    body.append(_kv_table(list(_versions_now().items())))
    page = (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{_e(title)}</title><style>{_CSS}</style></head>\n<body>\n"
        + "\n".join(body)
        + f"\n<script>{_JS}</script>\n</body></html>\n"
    )
    from bipedlab.sweep import write_atomic

    out = root / PAGE_NAME
    write_atomic(out, page.encode("utf-8"))
    if on_skip is not None:
        for rel, why in c.skipped:
            on_skip(rel, why)
    return out
