"""The report as Markdown and as self-contained HTML (figures embedded as data URIs).

Both are rendered from one plain structure, :class:`Document`, so they always say the
same thing."""

from __future__ import annotations

import base64
import html
import math
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Table:
    """A table: a caption, column headers and rows of cells (already formatted)."""

    caption: str
    headers: list[str]
    rows: list[list[str]]


@dataclass
class Section:
    """A titled section: paragraphs, tables and figures (file names under the run folder)."""

    title: str
    paragraphs: list[str] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    figures: list[tuple[str, str]] = field(default_factory=list)  # (file, caption)


@dataclass
class Document:
    title: str
    intro: list[str]
    sections: list[Section]


def fmt(x: float | None, digits: int = 4) -> str:
    """A number for a table: 4 significant digits, '—' for missing or non-finite."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{x:.{digits}g}"


def markdown(doc: Document) -> str:
    out = [f"# {doc.title}", ""]
    out += [p + "\n" for p in doc.intro]
    for s in doc.sections:
        out += [f"## {s.title}", ""]
        out += [p + "\n" for p in s.paragraphs]
        for t in s.tables:
            out += [f"**{t.caption}**", "", "| " + " | ".join(t.headers) + " |"]
            out.append("|" + "---|" * len(t.headers))
            out += ["| " + " | ".join(c.replace("|", "\\|") for c in r) + " |" for r in t.rows]
            out.append("")
        for file, caption in s.figures:
            out += [f"![{caption}]({file})", "", f"*{caption}*", ""]
    return "\n".join(out)


def _data_uri(path: Path) -> str:
    mime = "image/svg+xml" if path.suffix == ".svg" else "image/png"
    return f"data:{mime};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


_CSS = """
body{font-family:system-ui,sans-serif;max-width:70em;margin:2em auto;padding:0 1em;line-height:1.45}
table{border-collapse:collapse;margin:1em 0;font-size:.92em}
th,td{border:1px solid #bbb;padding:.25em .6em;text-align:left;vertical-align:top}
th{background:#eee} figure{margin:1.5em 0} figcaption{font-style:italic;color:#444}
img{max-width:100%} .reproduced{background:#dfd} .close{background:#ffd} .not{background:#fdd}
code{background:#f4f4f4;padding:0 .2em}
"""


def _cell(c: str) -> str:
    cls = {"reproduced": "reproduced", "close": "close", "not reproduced": "not"}.get(c)
    return f'<td class="{cls}">{html.escape(c)}</td>' if cls else f"<td>{html.escape(c)}</td>"


def html_page(doc: Document, root: Path) -> str:
    """Self-contained HTML; figure files are read from ``root`` and embedded."""
    out = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>{html.escape(doc.title)}</title><style>{_CSS}</style></head><body>",
        f"<h1>{html.escape(doc.title)}</h1>",
    ]
    out += [f"<p>{html.escape(p)}</p>" for p in doc.intro]
    for s in doc.sections:
        out.append(f"<h2>{html.escape(s.title)}</h2>")
        out += [f"<p>{html.escape(p)}</p>" for p in s.paragraphs]
        for t in s.tables:
            out.append(f"<table><caption>{html.escape(t.caption)}</caption><tr>")
            out += [f"<th>{html.escape(h)}</th>" for h in t.headers]
            out.append("</tr>")
            for r in t.rows:
                out.append("<tr>" + "".join(_cell(c) for c in r) + "</tr>")
            out.append("</table>")
        for file, caption in s.figures:
            out.append(
                f"<figure><img src='{_data_uri(root / file)}' alt='{html.escape(caption)}'>"
                f"<figcaption>{html.escape(caption)}</figcaption></figure>"
            )
    out.append("</body></html>")
    return "\n".join(out)
