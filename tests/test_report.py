"""The report people read: parsed (everywhere) and rendered by a headless browser (where
one is installed); and runs without figures, on purpose or without matplotlib."""

from __future__ import annotations

import base64
import contextlib
import io
import json
import os
import re
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import pytest

import prp3
from prp3.reproduce.document import Table, footnoted, is_number, numeric_columns, png_size, slug


class _Page(HTMLParser):
    """What the tests check in report.html: ids, links, images, cells, code, footer."""

    def __init__(self) -> None:
        super().__init__()
        self.ids: set[str] = set()
        self.links: list[str] = []
        self.images: list[dict[str, str]] = []
        self.headers: list[str] = []
        self.cells: list[tuple[str, str]] = []  # (class, text)
        self.code: list[str] = []
        self.footer = ""
        self.captions = 0
        self._in: list[tuple[str, dict[str, str]]] = []
        self._text: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = {k: v or "" for k, v in attrs}
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "a" and "href" in a:
            self.links.append(a["href"])
        if tag == "img":
            self.images.append(a)
        if tag == "figcaption":
            self.captions += 1
        if tag in ("th", "td", "code", "footer"):
            self._in.append((tag, a))
            self._text = []

    def handle_data(self, data: str) -> None:
        self._text.append(data)

    def handle_endtag(self, tag: str) -> None:
        if self._in and self._in[-1][0] == tag:
            _, a = self._in.pop()
            text = "".join(self._text)
            if tag == "th":
                self.headers.append(text)
            elif tag == "td":
                self.cells.append((a.get("class", ""), text))
            elif tag == "code":
                self.code.append(text)
            else:
                self.footer = text


def _parse(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


def test_every_contents_link_resolves_and_every_image_is_an_embedded_2x_png(reproduced: Path) -> None:
    page = _parse(reproduced / "report.html")
    internal = [h[1:] for h in page.links if h.startswith("#")]
    assert {"summary", "the-papers-results", "reading-study", "figures", "redo-any-number"} <= set(internal)
    assert all(i in page.ids for i in internal), set(internal) - page.ids
    assert len(page.images) >= 10 and page.captions == len(page.images)
    for img in page.images:
        head, _, data = img["src"].partition(",")
        assert head == "data:image/png;base64"
        png = base64.b64decode(data)
        w, h = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
        # Shown at half its pixel size: a 2x figure.
        assert (int(img["width"]), int(img["height"])) == (w // 2, h // 2)
        assert w >= 1200, "a figure below 2x resolution"
    assert "readings.md" in page.links and (reproduced / "readings.md").is_file()


def test_numbers_are_right_aligned_and_headers_are_human(reproduced: Path) -> None:
    page = _parse(reproduced / "report.html")
    numeric = [t for c, t in page.cells if c == "num"]
    assert len(numeric) > 50 and all(is_number(t) for t in numeric)
    # A number in a cell that is not marked numeric would be a left-aligned column.
    left = [t for c, t in page.cells if c != "num" and is_number(t) and t != "—"]
    assert len(left) < len(numeric) / 5, left[:10]
    assert not [h for h in page.headers if "_" in h], "a raw key as a header"
    assert "mean error (deg)" in page.headers and "RMS error (deg)" in page.headers


def test_repeated_reasons_are_footnotes(reproduced: Path) -> None:
    md = (reproduced / "report.md").read_text(encoding="utf-8")
    table = md.split("**The paper's numbers beside prp3's**")[1].split("\n\n**")[0]
    rows = [r for r in table.splitlines() if r.startswith("| ") and "---" not in r][1:]
    reasons = [r.rstrip(" |").rsplit(" | ", 1)[1] for r in rows]
    long_ones = [r for r in reasons if not r.startswith("[")]
    assert len(set(long_ones)) == len(long_ones), "a reason repeats instead of being a footnote"
    assert any(r.startswith("[1]") for r in reasons) and "\n[1] " in table


def test_the_redo_snippet_is_code_that_gives_the_reported_number(reproduced: Path) -> None:
    page = _parse(reproduced / "report.html")
    (snippet,) = [c for c in page.code if "prp3.paper.cascade" in c]
    scope: dict[str, Any] = {}
    with contextlib.redirect_stdout(io.StringIO()):
        exec(compile(snippet, "report-snippet", "exec"), scope)
    data = json.loads((reproduced / "metrics.json").read_text())
    want = data["joints"]["3"]["fuzzy-pi"]["mean_error_deg"]
    assert scope["r"].metrics()["mean_error_deg"] == pytest.approx(want, rel=1e-9)


def test_the_footer_says_when_and_with_what(reproduced: Path) -> None:
    import numpy as np

    footer = _parse(reproduced / "report.html").footer
    for needle in (f"prp3 {prp3.__version__}", "UTC", "Python ", f"numpy {np.__version__}", sys.platform.title()[:5]):
        assert needle in footer, needle


def _browser() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        if path := shutil.which(name):
            return path
    return None


_CHECK = """<script>
window.addEventListener('load', () => {
  const bad = [];
  for (const a of document.querySelectorAll('a[href^="#"]'))
    if (!document.getElementById(a.getAttribute('href').slice(1))) bad.push('link ' + a.getAttribute('href'));
  for (const img of document.querySelectorAll('img'))
    if (!img.complete || img.naturalWidth === 0) bad.push('image ' + img.alt.slice(0, 30));
  const r = document.createElement('pre'); r.id = 'prp3-check';
  const n = document.querySelectorAll('img').length;
  r.textContent = 'CHECK ' + n + ' images; ' + (bad.length ? bad.join('; ') : 'ok');
  document.body.appendChild(r);
});
</script></body>"""


@pytest.mark.skipif(_browser() is None, reason="no headless chromium installed")
def test_a_headless_browser_renders_the_report(reproduced: Path, tmp_path: Path) -> None:
    browser = _browser()
    assert browser is not None
    page = tmp_path / "checked.html"
    page.write_text((reproduced / "report.html").read_text(encoding="utf-8").replace("</body>", _CHECK))
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--hide-scrollbars"]
    dom = subprocess.run(
        [browser, *flags, "--virtual-time-budget=10000", "--dump-dom", page.as_uri()],
        capture_output=True,
        text=True,
        timeout=180,
    )
    found = re.search(r'id="prp3-check">CHECK (\d+) images; (.*?)</pre>', dom.stdout)
    assert found, dom.stderr[-2000:]
    assert found.group(2) == "ok" and int(found.group(1)) >= 10, found.group(0)
    # The screenshot is kept as an artefact: beside the report, or where CI collects them.
    shots = Path(os.environ.get("PRP3_ARTIFACTS", reproduced))
    shots.mkdir(parents=True, exist_ok=True)
    shot = shots / "report-screenshot.png"
    subprocess.run(
        [browser, *flags, "--window-size=1280,2400", f"--screenshot={shot}", (reproduced / "report.html").as_uri()],
        capture_output=True,
        timeout=180,
        check=True,
    )
    size = png_size(shot)
    assert size is not None and size[0] >= 1280


def _reproduce(tmp_path: Path, *args: str, block_matplotlib: bool = False) -> subprocess.CompletedProcess[str]:
    # Blocking matplotlib in sys.modules makes it unimportable, as on an install without it.
    pre = "import sys; sys.modules['matplotlib'] = None; " if block_matplotlib else ""
    code = pre + "from prp3.cli import main; sys.exit(main(sys.argv[1:]))"
    code = code if block_matplotlib else "import sys; " + code
    return subprocess.run(
        [sys.executable, "-c", code, "reproduce", "--out", "out", "--no-readings", *args],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )


@pytest.mark.parametrize("how", ["--no-plots", "without matplotlib"])
def test_a_run_without_figures_writes_everything_else(tmp_path: Path, how: str) -> None:
    blocked = how == "without matplotlib"
    proc = _reproduce(tmp_path, *([] if blocked else ["--no-plots"]), block_matplotlib=blocked)
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "out"
    for name in ("metrics.json", "report.md", "report.html", "trajectory.csv", "joints.csv", "servo.csv"):
        assert (out / name).stat().st_size > 0, name
    assert not (out / "figures").exists()
    assert "<img" not in (out / "report.html").read_text()
    assert "drew no figures" in (out / "report.md").read_text()
    said = [line for line in proc.stderr.splitlines() if "matplotlib" in line]
    assert len(said) == (1 if blocked else 0), proc.stderr
    data = json.loads((out / "metrics.json").read_text())
    assert data["joints"]["3"]["pi"]["lag_s"] > 0


def test_the_csvs_hold_the_runs(reproduced: Path) -> None:
    import numpy as np

    header = (reproduced / "servo.csv").read_text().splitlines()[0].split(",")
    assert all(h.isidentifier() for h in header)
    data = np.loadtxt(reproduced / "servo.csv", delimiter=",", skiprows=1)
    col = header.index("joint3_fuzzy_pi_error_deg")
    metrics = json.loads((reproduced / "metrics.json").read_text())["joints"]["3"]["fuzzy-pi"]
    assert float(np.abs(data[:, col]).max()) == pytest.approx(metrics["max_abs_error_deg"], rel=1e-12)


def test_document_helpers() -> None:
    assert slug("The paper's results") == "the-papers-results"
    assert [is_number(c) for c in ("1.5", "-2e-05", "—", "12 %", "3 and 1", "[1]")] == [True] * 4 + [False] * 2
    t = Table("c", ["a", "n", "why"], [["x", "1", "long reason"], ["y", "2", "long reason"], ["z", "—", "once"]])
    assert numeric_columns(t) == [False, True, False]
    f = footnoted(t, 2)
    assert [r[2] for r in f.rows] == ["[1]", "[1]", "once"] and f.footnotes == ["long reason"]
