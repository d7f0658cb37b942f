"""Find what a report shows in an experiment or sweep directory."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

FIGURE_SUFFIXES = (".png", ".svg", ".jpg", ".jpeg")
VIDEO_SUFFIXES = (".mp4", ".webm")
METRICS_NAMES = ("metrics.json", "summary.json")
CONFIG_NAMES = ("sweep.toml", "sweep.json", "config.toml", "config.json", "config.yaml")
#: Files the report writes itself (never shown as inputs).
OWN_PREFIX = "report"
_MAX_DEPTH = 4


@dataclass
class Contents:
    """What was found in a directory (paths relative to it).

    Attributes:
        root: The directory.
        sweep_manifest: The sweep's ``manifest.json`` if this is a sweep directory.
        figures: Image files.
        videos: Video files.
        metrics: ``metrics.json`` / ``summary.json`` files with their parsed content.
        tables: Parquet or CSV data files outside a sweep's ``results/``.
        configs: Configuration files with their text.
        skipped: Files that looked like inputs but could not be used, with the reason (a
            corrupt ``metrics.json``, an unreadable configuration, a broken ``manifest.json``).
    """

    root: Path
    sweep_manifest: dict[str, Any] | None = None
    figures: list[Path] = field(default_factory=list)
    videos: list[Path] = field(default_factory=list)
    metrics: list[tuple[Path, Any]] = field(default_factory=list)
    tables: list[Path] = field(default_factory=list)
    configs: list[tuple[Path, str]] = field(default_factory=list)
    skipped: list[tuple[Path, str]] = field(default_factory=list)


def _why(exc: Exception) -> str:
    """A short reason for an unreadable file."""
    if isinstance(exc, UnicodeDecodeError):
        return "not UTF-8 text"
    if isinstance(exc, json.JSONDecodeError):
        return f"not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno})"
    if isinstance(exc, OSError):
        return f"cannot be read ({exc.strerror or exc})"
    return str(exc)


def _walk(root: Path) -> list[Path]:
    out: list[Path] = []

    def rec(d: Path, depth: int) -> None:
        try:
            entries = sorted(d.iterdir())
        except OSError:
            return
        for p in entries:
            if p.name.startswith(".") or p.name == "__pycache__":
                continue
            if p.is_dir() and not p.is_symlink():
                if depth < _MAX_DEPTH:
                    rec(p, depth + 1)
            elif p.is_file():
                out.append(p)

    rec(root, 0)
    return out


def collect(root: str | Path) -> Contents:
    """Scan ``root`` (up to four levels deep, hidden entries skipped).

    Args:
        root: The experiment or sweep directory.

    Returns:
        The :class:`Contents` found.
    """
    root = Path(root)
    c = Contents(root=root)
    manifest = root / "manifest.json"
    if manifest.is_file():
        try:
            m = json.loads(manifest.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            c.skipped.append((Path(manifest.name), _why(exc)))
        else:
            if not isinstance(m, dict):
                c.skipped.append((Path(manifest.name), "not a JSON object"))
            elif str(m.get("format", "")).startswith("bipedlab-sweep"):
                c.sweep_manifest = m
    sweep_results = (root / "results").resolve() if c.sweep_manifest else None
    for p in _walk(root):
        rel = p.relative_to(root)
        name = p.name.lower()
        if name.startswith(OWN_PREFIX):
            continue
        suffix = p.suffix.lower()
        if suffix in FIGURE_SUFFIXES:
            c.figures.append(rel)
        elif suffix in VIDEO_SUFFIXES:
            c.videos.append(rel)
        elif name in METRICS_NAMES:
            try:
                c.metrics.append((rel, json.loads(p.read_text(encoding="utf-8"))))
            except (OSError, ValueError) as exc:
                c.skipped.append((rel, _why(exc)))
        elif name in CONFIG_NAMES or (suffix == ".toml" and p.parent == root):
            try:
                c.configs.append((rel, p.read_text(encoding="utf-8", errors="replace")))
            except OSError as exc:
                c.skipped.append((rel, _why(exc)))
        elif suffix in (".parquet", ".csv"):
            if sweep_results is not None and sweep_results in p.resolve().parents:
                continue  # the sweep's own rows are shown from load_results
            c.tables.append(rel)
    return c


def flatten(obj: Any, prefix: str = "") -> list[tuple[str, Any]]:
    """Nested dicts/lists as ``(dotted.key, value)`` pairs (lists of scalars kept whole)."""
    items: list[tuple[str, Any]] = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            items += flatten(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(obj, list) and any(isinstance(v, dict | list) for v in obj):
        for i, v in enumerate(obj):
            items += flatten(v, f"{prefix}[{i}]")
    else:
        items.append((prefix, obj))
    return items
