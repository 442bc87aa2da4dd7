"""The report as Markdown and as self-contained HTML (figures embedded as data URIs).

Both are rendered from one plain structure, :class:`Document`, so they always say the
same thing."""

from __future__ import annotations

import base64
import html
import math
import re
import struct
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Table:
    """A table: a caption, column headers and rows of cells (already formatted), and the
    footnotes its cells point to as ``[n]``."""

    caption: str
    headers: list[str]
    rows: list[list[str]]
    footnotes: list[str] = field(default_factory=list)


@dataclass
class Section:
    """A titled section: paragraphs, tables, figures (file names under the run folder) and
    code blocks."""

    title: str
    paragraphs: list[str] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    figures: list[tuple[str, str]] = field(default_factory=list)  # (file, caption)
    code: list[str] = field(default_factory=list)

    @property
    def anchor(self) -> str:
        """The section's id: its title in lower case, words joined by '-'."""
        return slug(self.title)


@dataclass
class Document:
    title: str
    intro: list[str]
    sections: list[Section]
    footer: list[str] = field(default_factory=list)


def slug(title: str) -> str:
    """An HTML id from a title, as GitHub makes Markdown anchors: lower case, other
    characters than letters, digits, spaces and '-' dropped, spaces made '-'."""
    return re.sub(r"[^a-z0-9 -]", "", title.lower()).strip().replace(" ", "-")


#: A table cell that is a number (or a missing one): right-aligned.
_NUMBER = re.compile(r"^(—|[-+−]?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?( ?%)?)$")


def is_number(cell: str) -> bool:
    """Whether a formatted cell is a number ('—' stands for a missing one)."""
    return bool(_NUMBER.match(cell.strip()))


def numeric_columns(t: Table) -> list[bool]:
    """Columns whose every cell is a number (and not all '—')."""
    cols = []
    for j in range(len(t.headers)):
        cells = [r[j] for r in t.rows if j < len(r)]
        cols.append(bool(cells) and all(is_number(c) for c in cells) and any(c != "—" for c in cells))
    return cols


def footnoted(table: Table, column: int, min_repeats: int = 2) -> Table:
    """``table`` with each text of ``column`` that repeats ``min_repeats`` times or more
    moved to a footnote and replaced by its marker ``[n]`` (numbered in order of use)."""
    counts: dict[str, int] = {}
    for r in table.rows:
        counts[r[column]] = counts.get(r[column], 0) + 1
    notes: list[str] = list(table.footnotes)
    rows = []
    for r in table.rows:
        c = r[column]
        if c and counts[c] >= min_repeats:
            if c not in notes:
                notes.append(c)
            r = [*r[:column], f"[{notes.index(c) + 1}]", *r[column + 1 :]]
        rows.append(r)
    return Table(table.caption, table.headers, rows, notes)


def fmt(x: float | None, digits: int = 4) -> str:
    """A number for a table: 4 significant digits, '—' for missing or non-finite."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{x:.{digits}g}"


def markdown(doc: Document) -> str:
    out = [f"# {doc.title}", ""]
    out += [p + "\n" for p in doc.intro]
    out += ["**Contents**", ""] + [f"{i}. [{s.title}](#{s.anchor})" for i, s in enumerate(doc.sections, 1)] + [""]
    for s in doc.sections:
        out += [f"## {s.title}", ""]
        out += [p + "\n" for p in s.paragraphs]
        for t in s.tables:
            out += _markdown_table(t)
        for file, caption in s.figures:
            out += [f"![{caption}]({file})", "", f"*{caption}*", ""]
        for code in s.code:
            out += ["```python", code, "```", ""]
    if doc.footer:
        out += ["---", ""] + [f"<sub>{line}</sub>  " for line in doc.footer] + [""]
    return "\n".join(out)


def _markdown_table(t: Table) -> list[str]:
    align = ["---:" if n else "---" for n in numeric_columns(t)]
    out = [f"**{t.caption}**", "", "| " + " | ".join(t.headers) + " |", "| " + " | ".join(align) + " |"]
    out += ["| " + " | ".join(c.replace("|", "\\|") for c in r) + " |" for r in t.rows]
    out += [""] + [f"[{i}] {n}  " for i, n in enumerate(t.footnotes, 1)] + [""] * bool(t.footnotes)
    return out


def _data_uri(path: Path) -> str:
    mime = "image/svg+xml" if path.suffix == ".svg" else "image/png"
    return f"data:{mime};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


_CSS = """
body{font-family:system-ui,sans-serif;max-width:72em;margin:2em auto;padding:0 1em;line-height:1.45;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:.92em}
caption{text-align:left;font-weight:600;padding:.3em 0}
th,td{border:1px solid #bbb;padding:.25em .6em;text-align:left;vertical-align:top}
th{background:#eee} td.num,th.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
figure{margin:1.5em 0} figcaption{color:#444;max-width:60em}
img{max-width:100%;height:auto} .reproduced{background:#dfd} .close{background:#ffd} .not{background:#fdd}
code,pre{background:#f4f4f4} code{padding:0 .2em} pre{padding:.7em 1em;overflow-x:auto}
nav ol{columns:2} .notes{font-size:.85em;color:#444;margin-top:-.5em}
footer{margin-top:3em;border-top:1px solid #bbb;font-size:.85em;color:#555}
"""


def _cell(c: str, numeric: bool) -> str:
    cls = {"reproduced": "reproduced", "close": "close", "not reproduced": "not"}.get(c)
    if numeric:
        cls = "num"
    return f'<td class="{cls}">{html.escape(c)}</td>' if cls else f"<td>{html.escape(c)}</td>"


def png_size(path: Path) -> tuple[int, int] | None:
    """(width, height) in pixels of a PNG file, from its header (None: not a PNG)."""
    head = path.read_bytes()[:24]
    if len(head) < 24 or head[:8] != b"\x89PNG\r\n\x1a\n":
        return None
    w, h = struct.unpack(">II", head[16:24])
    return int(w), int(h)


def _figure(root: Path, file: str, caption: str) -> str:
    # 2x figures: shown at half their pixel size, so they stay sharp on high-density screens.
    size = png_size(root / file) if file.endswith(".png") else None
    dims = f" width='{size[0] // 2}' height='{size[1] // 2}'" if size else ""
    anchor = slug(Path(file).stem)
    return (
        f"<figure id='fig-{anchor}'><img src='{_data_uri(root / file)}'{dims} alt='{html.escape(caption)}'>"
        f"<figcaption>{html.escape(caption)}</figcaption></figure>"
    )


def _html_table(t: Table) -> list[str]:
    numeric = numeric_columns(t)
    out = [f"<table><caption>{html.escape(t.caption)}</caption><tr>"]
    out += [f"<th{' class=num' if n else ''}>{html.escape(h)}</th>" for h, n in zip(t.headers, numeric)]
    out.append("</tr>")
    for r in t.rows:
        out.append("<tr>" + "".join(_cell(c, n) for c, n in zip(r, numeric)) + "</tr>")
    out.append("</table>")
    if t.footnotes:
        out.append("<ol class='notes'>" + "".join(f"<li>{html.escape(n)}</li>" for n in t.footnotes) + "</ol>")
    return out


def _linked(text: str) -> str:
    """Escaped text with its Markdown links [label](target) made HTML links."""
    parts = re.split(r"\[([^\]]+)\]\(([^)\s]+)\)", text)
    out = [html.escape(parts[0])]
    for i in range(1, len(parts), 3):
        out.append(f"<a href='{html.escape(parts[i + 1])}'>{html.escape(parts[i])}</a>{html.escape(parts[i + 2])}")
    return "".join(out)


def html_page(doc: Document, root: Path) -> str:
    """Self-contained HTML; figure files are read from ``root`` and embedded."""
    out = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<meta name='viewport' content='width=device-width, initial-scale=1'>",
        f"<title>{html.escape(doc.title)}</title><style>{_CSS}</style></head><body>",
        f"<h1>{html.escape(doc.title)}</h1>",
    ]
    out += [f"<p>{_linked(p)}</p>" for p in doc.intro]
    out.append("<nav id='contents'><h2>Contents</h2><ol>")
    out += [f"<li><a href='#{s.anchor}'>{html.escape(s.title)}</a></li>" for s in doc.sections]
    out.append("</ol></nav>")
    for s in doc.sections:
        out.append(f"<section id='{s.anchor}'><h2>{html.escape(s.title)}</h2>")
        out += [f"<p>{_linked(p)}</p>" for p in s.paragraphs]
        for t in s.tables:
            out += _html_table(t)
        out += [_figure(root, file, caption) for file, caption in s.figures]
        out += [f"<pre><code class='language-python'>{html.escape(c)}</code></pre>" for c in s.code]
        out.append("<p><a href='#contents'>↑ contents</a></p></section>")
    if doc.footer:
        out.append("<footer>" + "<br>".join(html.escape(line) for line in doc.footer) + "</footer>")
    out.append("</body></html>")
    return "\n".join(out)
