"""Self-contained, deterministic HTML report engine (sections, tables, embedded PNG figures).

A :class:`Report` holds ordered :class:`Section` objects; each section holds blocks
(paragraphs, tables, figures, notes, warnings). :meth:`Report.write` produces ONE HTML
file: inline CSS (with ``@media print`` rules), figures embedded as base64 PNG data URIs,
no JavaScript, no external resource. The output depends only on what was added, so the
same content gives a byte-identical file (no timestamp unless the caller passes one).

:func:`mission_report` creates the ten sections of the per-mission report in the
paper's order (ids in :data:`SECTIONS`); :data:`FIGURES` names each figure, the section
it belongs to, the paper's figure it corresponds to, and its caption file in
``workflow/report/`` (shared with ``snakemake --report``).  "The paper" is *TVC Control,
First Bending Mode and Aero-elasticity: Post flight reconstruction of VEGA LARES mission*,
the post-flight analysis of VEGA VV01 that the workflow follows.

Example
-------
>>> rep = mission_report("VV01")
>>> sec = rep["verdict"].paragraph("The cause is the aero-elastic wind excitation.")
>>> sec = sec.table([{"hypothesis": "delay", "status": "discarded"}])  # blocks chain
>>> rep.write("results/VV01/report.html")        # doctest: +SKIP
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "SECTIONS",
    "FIGURES",
    "Link",
    "Section",
    "Report",
    "mission_report",
    "figure_caption",
    "save_figure",
    "figure_png",
    "provenance_info",
    "add_provenance",
]

#: Section ids and titles of the per-mission report, in order.
SECTIONS: tuple[tuple[str, str], ...] = (
    ("mission", "1. Mission and data"),
    ("observation", "2. The observation"),
    ("modal", "3. Modal identification"),
    ("control", "4. Control loop"),
    ("aeroelastic", "5. Aero-elasticity and wind"),
    ("hypotheses", "6. Hypotheses"),
    ("verdict", "7. Verdict"),
    ("scorecard", "8. Scorecard (synthetic missions only)"),
    ("paper-vs-postflight", "9. Paper vs postflight"),
    ("provenance", "10. Provenance"),
)

#: Figure id -> (section id, paper figure or "" when the paper has none). The caption is
#: ``workflow/report/{id}.rst`` (see :func:`figure_caption`).
FIGURES: dict[str, tuple[str, str]] = {
    "trajectory": ("mission", "Figure 4"),
    "observation": ("observation", "Figure 1"),
    "band_4hz": ("observation", "Figure 2"),
    "spectrogram": ("observation", ""),
    "tvc_check": ("observation", ""),
    "modes": ("modal", "Figure 3"),
    "stabilisation": ("modal", ""),
    "nichols": ("control", "Figure 6"),
    "cnaphi": ("aeroelastic", "Figure 7"),
    "wind_efficiency": ("aeroelastic", "Figure 8"),
    "elastic_rate": ("aeroelastic", "Figures 9-10"),
    "extended": ("verdict", "Figure 11"),
}

_CAPTION_DIR = Path(__file__).resolve().parents[3] / "workflow" / "report"
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_ID_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_\-]*$")

_CSS = """
:root { --fg:#1b1f24; --muted:#57606a; --line:#d0d7de; --accent:#0b5394; --warn:#9a6700;
        --warnbg:#fff8c5; --notebg:#eef4fb; }
* { box-sizing: border-box; }
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; color: var(--fg);
       max-width: 62rem; margin: 0 auto; padding: 1.5rem; line-height: 1.45; font-size: 15px; }
header h1 { margin-bottom: .2rem; }
header p.subtitle { color: var(--muted); margin-top: 0; }
nav.toc { border: 1px solid var(--line); padding: .5rem 1rem; margin: 1rem 0 2rem 0; }
nav.toc ol { margin: .2rem 0; padding-left: 1.2rem; list-style: none; columns: 2; }
nav.toc a { color: var(--accent); text-decoration: none; }
section { margin-bottom: 2.5rem; }
h2 { border-bottom: 2px solid var(--accent); padding-bottom: .2rem; color: var(--accent); }
h3 { margin-bottom: .3rem; }
figure { margin: 1rem 0; text-align: center; }
figure img { max-width: 100%; height: auto; border: 1px solid var(--line); }
figcaption { font-size: .9rem; color: var(--muted); text-align: left; margin-top: .3rem; }
table { border-collapse: collapse; margin: .8rem 0; font-size: .88rem; }
caption { caption-side: top; text-align: left; font-weight: bold; padding-bottom: .3rem; }
th, td { border: 1px solid var(--line); padding: .25rem .5rem; vertical-align: top; }
th { background: #f6f8fa; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
table.kv th { width: 14rem; }
code, td.mono { font-family: "DejaVu Sans Mono", Menlo, monospace; font-size: .82rem;
                word-break: break-all; }
div.note { background: var(--notebg); border-left: 4px solid var(--accent); padding: .5rem .8rem;
           margin: .8rem 0; }
div.warning { background: var(--warnbg); border-left: 4px solid var(--warn); padding: .5rem .8rem;
              margin: .8rem 0; }
p.empty { color: var(--muted); font-style: italic; }
div.summary { border: 2px solid var(--accent); background: var(--notebg); padding: .6rem 1rem; margin: 1rem 0; }
div.summary h2 { margin-top: .2rem; }
div.summary dt { font-weight: bold; margin-top: .5rem; }
div.summary dd { margin-left: 1.2rem; }
div.summary dd.flag { color: var(--warn); }
div.summary ul { margin: .2rem 0; padding-left: 1.2rem; }
footer { color: var(--muted); font-size: .8rem; border-top: 1px solid var(--line); padding-top: .5rem; }
@media print {
  body { max-width: none; padding: 0; font-size: 10.5pt; }
  nav.toc { display: none; }
  a { color: inherit; text-decoration: none; }
  h2 { page-break-after: avoid; break-after: avoid; }
  section { page-break-before: auto; }
  figure, table, div.note, div.warning { page-break-inside: avoid; break-inside: avoid; }
  figure img { max-height: 22cm; border: none; }
  @page { size: A4; margin: 1.5cm; }
}
"""


@dataclass(frozen=True)
class Link:
    """A table cell or text rendered as a hyperlink.

    Attributes
    ----------
    text : str
        Text shown (HTML-escaped when rendered).
    href : str
        Target: a path relative to the report, or an ``#anchor``.
    """

    text: str
    href: str


def _esc(text) -> str:
    return html.escape(str(text), quote=True)


def _check_id(ident: str, what: str) -> str:
    if not isinstance(ident, str) or not _ID_RE.match(ident):
        raise ValueError(f"{what} id {ident!r} must start with a letter and contain only "
                         f"letters, digits, '_' or '-'")
    return ident


def _format_cell(value, fmt: str) -> tuple[str, bool]:
    """HTML of one cell value and whether it is numeric."""
    if isinstance(value, Link):
        return f'<a href="{_esc(value.href)}">{_esc(value.text)}</a>', False
    if value is None:
        return "&#8212;", False
    if isinstance(value, (bool, np.bool_)):
        return ("yes" if value else "no"), False
    if isinstance(value, (int, np.integer)):
        return _esc(int(value)), True
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return "n/a", True
        return _esc(format(v, fmt)), True
    if isinstance(value, (list, tuple)):
        if all(isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) for v in value) \
                and value:
            return _esc("[" + ", ".join(_format_cell(v, fmt)[0] for v in value) + "]"), True
        return "<br>".join(_format_cell(v, fmt)[0] for v in value) if value else "&#8212;", False
    if isinstance(value, dict):
        return _esc(json.dumps(value, sort_keys=True, default=str)), False
    return _esc(value), False


def figure_png(fig, *, dpi: int = 100) -> bytes:
    """PNG bytes of a matplotlib Figure, rendered deterministically with Agg.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to render.
    dpi : int
        Resolution, dots per inch (fixed so reruns are byte-identical).

    Returns
    -------
    bytes
        A PNG without the ``Software`` text chunk or any timestamp.
    """
    # savefig(format="png") renders with Agg whatever the interactive backend.
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None}, facecolor="white",
                edgecolor="white")
    return buf.getvalue()


def save_figure(fig, path, *, dpi: int = 100) -> Path:
    """Write a matplotlib Figure as a deterministic PNG (same figure, same bytes).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to save.
    path : path-like
        Destination ``.png`` (parent directories are created).
    dpi : int
        Resolution, dots per inch.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(figure_png(fig, dpi=dpi))
    return path


def _rst_to_text(text: str) -> str:
    """Plain text of a short reStructuredText caption (inline markup stripped)."""
    text = re.sub(r":\w+:`([^`]*)`", r"\1", text)
    text = re.sub(r"`([^`<]*?)\s*<[^>]*>`_", r"\1", text)
    text = text.replace("``", "").replace("**", "").replace("`", "")
    text = re.sub(r"(?<!\w)\*([^*]+)\*(?!\w)", r"\1", text)
    lines = [ln.strip() for ln in text.splitlines()]
    return " ".join(ln for ln in lines if ln and not ln.startswith(".."))


def figure_caption(fig_id: str, caption_dir=None) -> str:
    """Plain-text caption of a report figure, read from ``workflow/report/{fig_id}.rst``.

    Parameters
    ----------
    fig_id : str
        A key of :data:`FIGURES`.
    caption_dir : path-like or None
        Directory of the ``.rst`` captions; ``None`` means the repository's
        ``workflow/report/``.

    Returns
    -------
    str
        The caption, inline reST markup and comment lines stripped (the paper's figure
        number, when any, is part of the caption text).

    Raises
    ------
    KeyError
        ``fig_id`` is not a known figure.
    FileNotFoundError
        The caption file does not exist.
    """
    if fig_id not in FIGURES:
        raise KeyError(f"unknown figure id {fig_id!r} (expected one of: {', '.join(FIGURES)})")
    d = Path(caption_dir) if caption_dir is not None else _CAPTION_DIR
    return _rst_to_text((d / f"{fig_id}.rst").read_text())


class Section:
    """One report section: an id (the HTML anchor), a title and an ordered list of blocks.

    Build it through :meth:`Report.section`; every adder returns the section so calls chain.

    Parameters
    ----------
    report : Report
        The report the section belongs to (figure ids and numbers are report-wide).
    ident : str
        Section id, the HTML ``id`` of its ``<section>``.
    title : str
        Heading shown in the document and its table of contents.
    """

    def __init__(self, report: "Report", ident: str, title: str):
        self._report = report
        self.id = ident
        self.title = title
        self.blocks: list[str] = []

    # -- text
    def heading(self, text: str) -> "Section":
        """Add a sub-heading (``<h3>``).

        Parameters
        ----------
        text : str
            Heading text (escaped).
        """
        self.blocks.append(f"<h3>{_esc(text)}</h3>")
        return self

    def paragraph(self, text: str) -> "Section":
        """Add a paragraph.

        Parameters
        ----------
        text : str
            Paragraph text, escaped (no HTML passes through).
        """
        self.blocks.append(f"<p>{_esc(text)}</p>")
        return self

    def note(self, text: str) -> "Section":
        """Add a highlighted note.

        Parameters
        ----------
        text : str
            Note text (escaped).
        """
        self.blocks.append(f'<div class="note"><strong>Note.</strong> {_esc(text)}</div>')
        return self

    def warning(self, text: str) -> "Section":
        """Add a warning box, e.g. for a stage whose output is missing.

        Parameters
        ----------
        text : str
            Warning text (escaped).
        """
        self.blocks.append(f'<div class="warning"><strong>Warning.</strong> {_esc(text)}</div>')
        return self

    def bullets(self, items) -> "Section":
        """Add a bulleted list.

        Parameters
        ----------
        items : iterable of str
            List items (each escaped).
        """
        lis = "".join(f"<li>{_esc(i)}</li>" for i in items)
        self.blocks.append(f"<ul>{lis}</ul>")
        return self

    # -- tables
    def table(self, rows, *, columns=None, caption: str | None = None, id: str | None = None,
              fmt: str = ".4g", headers: dict | None = None) -> "Section":
        """Add an HTML table.

        Parameters
        ----------
        rows : list of dict or list of sequence
            One dict per row (keys are column names), or one sequence per row together
            with ``columns``.
        columns : list of str or None
            Column order. ``None`` means the keys of the rows in first-seen order
            (required when rows are sequences).
        caption : str or None
            Table caption (escaped).
        id : str or None
            HTML id of the table (letters, digits, ``_``, ``-``).
        fmt : str
            Format spec of float cells (``format(value, fmt)``); NaN shows ``n/a``,
            ``None`` a dash, booleans yes/no, :class:`Link` a hyperlink.
        headers : dict or None
            Display names of columns (e.g. units: ``{"f": "f (Hz)"}``).

        Raises
        ------
        ValueError
            Sequence rows without ``columns``, or a row whose length differs from it.
        """
        rows = list(rows)
        if columns is None:
            if any(not isinstance(r, dict) for r in rows):
                raise ValueError("table rows that are not dicts need columns=[...]")
            columns = []
            for r in rows:
                for k in r:
                    if k not in columns:
                        columns.append(k)
        columns = list(columns)
        headers = headers or {}
        out = ["<table" + (f' id="{_check_id(id, "table")}"' if id else "") + ">"]
        if caption:
            out.append(f"<caption>{_esc(caption)}</caption>")
        out.append("<thead><tr>" + "".join(f"<th>{_esc(headers.get(c, c))}</th>" for c in columns)
                   + "</tr></thead><tbody>")
        for i, r in enumerate(rows):
            if isinstance(r, dict):
                values = [r.get(c) for c in columns]
            else:
                values = list(r)
                if len(values) != len(columns):
                    raise ValueError(f"table row {i} has {len(values)} cells, expected {len(columns)} "
                                     f"(columns={columns})")
            cells = []
            for v in values:
                text, numeric = _format_cell(v, fmt)
                cells.append(f'<td class="num">{text}</td>' if numeric else f"<td>{text}</td>")
            out.append("<tr>" + "".join(cells) + "</tr>")
        if not rows:
            out.append(f'<tr><td colspan="{max(len(columns), 1)}">(no rows)</td></tr>')
        out.append("</tbody></table>")
        self.blocks.append("".join(out))
        return self

    def key_values(self, mapping: dict, *, caption: str | None = None, id: str | None = None,
                   mono: bool = False, fmt: str = ".6g") -> "Section":
        """Add a two-column table of ``key: value`` pairs.

        Parameters
        ----------
        mapping : dict
            Rows, in the dict's order; values are formatted as in :meth:`table`.
        caption : str or None
            Table caption (escaped).
        id : str or None
            HTML id of the table.
        mono : bool
            Set values in a monospace font (hashes, commits).
        fmt : str
            Format spec of float values.
        """
        out = ['<table class="kv"' + (f' id="{_check_id(id, "table")}"' if id else "") + ">"]
        if caption:
            out.append(f"<caption>{_esc(caption)}</caption>")
        out.append("<tbody>")
        for k, v in mapping.items():
            text, numeric = _format_cell(v, fmt)
            cls = ' class="mono"' if mono else (' class="num"' if numeric else "")
            out.append(f"<tr><th>{_esc(k)}</th><td{cls}>{text}</td></tr>")
        out.append("</tbody></table>")
        self.blocks.append("".join(out))
        return self

    # -- figures
    def figure(self, fig, caption: str | None = None, *, id: str, dpi: int = 100) -> "Section":
        """Embed a figure as a base64 PNG data URI.

        Parameters
        ----------
        fig : matplotlib.figure.Figure or path-like or bytes
            A Figure (rendered with :func:`figure_png`), a PNG file or PNG bytes.
        caption : str or None
            Caption (escaped). ``None`` reads ``workflow/report/{id}.rst`` when ``id`` is
            one of :data:`FIGURES` (else the caption is empty).
        id : str
            Figure id, unique in the report; the ``<figure>`` gets ``id="fig-{id}"`` and
            the ``<img>`` ``id="img-{id}"``.
        dpi : int
            Resolution used when ``fig`` is a Figure, dots per inch.

        Raises
        ------
        ValueError
            Duplicate or malformed id, or data that is not a PNG.
        FileNotFoundError
            ``fig`` is a path that does not exist.
        """
        _check_id(id, "figure")
        if id in self._report._figure_ids:
            raise ValueError(f"figure id {id!r} is already used in this report")
        if isinstance(fig, (bytes, bytearray)):
            png = bytes(fig)
            origin = "PNG bytes"
        elif isinstance(fig, (str, Path)):
            png = Path(fig).read_bytes()
            origin = str(fig)
        elif hasattr(fig, "savefig"):
            png = figure_png(fig, dpi=dpi)
            origin = "Figure"
        else:
            raise ValueError(f"figure {id!r}: expected a matplotlib Figure, a PNG path or PNG bytes, "
                             f"got {type(fig).__name__}")
        if not png.startswith(_PNG_SIGNATURE):
            raise ValueError(f"figure {id!r}: {origin} is not a PNG (bad signature)")
        if caption is None:
            caption = ""
            if id in FIGURES:
                try:
                    caption = figure_caption(id)
                except FileNotFoundError:
                    caption = ""
        self._report._figure_ids.append(id)
        number = len(self._report._figure_ids)
        label = f"Figure {number}."  # the caption files name the paper's figure themselves
        data = base64.b64encode(png).decode("ascii")
        alt = caption.split(". ")[0] if caption else id
        self.blocks.append(
            f'<figure id="fig-{id}"><img id="img-{id}" alt="{_esc(alt)}" '
            f'src="data:image/png;base64,{data}">'
            f"<figcaption><strong>{_esc(label)}</strong> {_esc(caption)}</figcaption></figure>"
        )
        return self

    def to_html(self) -> str:
        """HTML of the section (an empty section says so)."""
        body = "\n".join(self.blocks) if self.blocks else '<p class="empty">No content for this section.</p>'
        return f'<section id="{self.id}">\n<h2>{_esc(self.title)}</h2>\n{body}\n</section>'


class Report:
    """An ordered set of sections written as one self-contained HTML file.

    Parameters
    ----------
    title : str
        Document title.
    subtitle : str or None
        A line under the title (e.g. the mission description).
    footer : str or None
        A line at the bottom (e.g. ``"postflight 0.1.0, run 2024-05-01"``); nothing is
        added implicitly, so the output is reproducible.
    """

    def __init__(self, title: str, *, subtitle: str | None = None, footer: str | None = None):
        self.title = title
        self.subtitle = subtitle
        self.footer = footer
        self._sections: dict[str, Section] = {}
        self._figure_ids: list[str] = []
        self._summary: list[tuple[str, list[str], bool]] = []

    def summary(self, heading: str, items, *, flag: bool = False) -> "Report":
        """Add an entry to the summary box shown above the table of contents.

        Parameters
        ----------
        heading : str
            The entry's term ("Observed", "Verdict", ...), escaped.
        items : str or iterable of str
            One sentence, or several (a list), escaped.
        flag : bool
            Highlight the entry (findings outside their ranges).

        Returns
        -------
        Report
            ``self``, so calls chain.
        """
        items = [items] if isinstance(items, str) else [str(i) for i in items]
        self._summary.append((str(heading), items, bool(flag)))
        return self

    def _summary_html(self) -> str:
        if not self._summary:
            return ""
        out = ['<div class="summary" id="summary"><h2>Summary</h2><dl>']
        for heading, items, flag in self._summary:
            cls = ' class="flag"' if flag else ""
            body = (_esc(items[0]) if len(items) == 1 else
                    "<ul>" + "".join(f"<li>{_esc(i)}</li>" for i in items) + "</ul>") if items else "&#8212;"
            out.append(f"<dt>{_esc(heading)}</dt><dd{cls}>{body}</dd>")
        out.append("</dl></div>")
        return "".join(out)

    def section(self, id: str, title: str | None = None) -> Section:
        """Return the section ``id``, creating it (appended, with ``title``) if new.

        Parameters
        ----------
        id : str
            Section id (HTML anchor): a letter, then letters, digits, ``_`` or ``-``.
        title : str, optional
            Heading of a new section; for an existing one it must be None or equal its title.

        Returns
        -------
        Section

        Raises
        ------
        ValueError
            A new section without a title, or a malformed id.
        """
        _check_id(id, "section")
        if id in self._sections:
            sec = self._sections[id]
            if title is not None and title != sec.title:
                raise ValueError(f"section {id!r} already exists with title {sec.title!r}, not {title!r}")
            return sec
        if title is None:
            raise ValueError(f"new section {id!r} needs a title")
        sec = Section(self, id, title)
        self._sections[id] = sec
        return sec

    def __getitem__(self, id: str) -> Section:
        try:
            return self._sections[id]
        except KeyError:
            raise KeyError(f"no section {id!r} (sections: {', '.join(self._sections)})") from None

    def named_figure(self, fig_id: str, fig, *, caption: str | None = None, dpi: int = 100) -> Section:
        """Embed one of the report's named figures (:data:`FIGURES`) in its own section.

        Parameters
        ----------
        fig_id : str
            A key of :data:`FIGURES` (e.g. ``"nichols"``); the figure goes to the section
            listed there, which must exist (see :func:`mission_report`).
        fig : matplotlib.figure.Figure or path-like or bytes
            As for :meth:`Section.figure`.
        caption : str or None
            ``None`` uses ``workflow/report/{fig_id}.rst``.
        dpi : int
            Resolution when ``fig`` is a Figure, dots per inch.

        Returns
        -------
        Section
            The section that received the figure.

        Raises
        ------
        KeyError
            Unknown ``fig_id``, or its section is not in this report.
        """
        if fig_id not in FIGURES:
            raise KeyError(f"unknown figure id {fig_id!r} (expected one of: {', '.join(FIGURES)})")
        return self[FIGURES[fig_id][0]].figure(fig, caption, id=fig_id, dpi=dpi)

    @property
    def sections(self) -> list[Section]:
        """Sections in document order."""
        return list(self._sections.values())

    @property
    def figure_ids(self) -> list[str]:
        """Figure ids in document order of insertion."""
        return list(self._figure_ids)

    def to_html(self) -> str:
        """The whole document as a string."""
        toc = "".join(f'<li><a href="#{s.id}">{_esc(s.title)}</a></li>' for s in self.sections)
        parts = [
            "<!DOCTYPE html>",
            '<html lang="en">',
            "<head>",
            '<meta charset="utf-8">',
            '<meta name="viewport" content="width=device-width, initial-scale=1">',
            f"<title>{_esc(self.title)}</title>",
            f"<style>{_CSS}</style>",
            "</head>",
            "<body>",
            f"<header><h1>{_esc(self.title)}</h1>"
            + (f'<p class="subtitle">{_esc(self.subtitle)}</p>' if self.subtitle else "")
            + "</header>",
            self._summary_html(),
            f'<nav class="toc"><strong>Contents</strong><ol>{toc}</ol></nav>',
            "<main>",
            *[s.to_html() for s in self.sections],
            "</main>",
        ]
        if self.footer:
            parts.append(f"<footer>{_esc(self.footer)}</footer>")
        parts += ["</body>", "</html>", ""]
        return "\n".join(parts)

    def write(self, path) -> Path:
        """Write the self-contained HTML file (UTF-8, ``\\n`` line ends); returns ``path``.

        Parameters
        ----------
        path : path-like
            HTML file (parent directories are created; written through a temporary file).

        Returns
        -------
        pathlib.Path
        """
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_bytes(self.to_html().encode("utf-8"))
        tmp.replace(path)
        return path


def mission_report(mission: str, *, description: str | None = None, synthetic: bool = True,
                   footer: str | None = None) -> Report:
    """A :class:`Report` with the ten per-mission sections of :data:`SECTIONS`, empty.

    Parameters
    ----------
    mission : str
        Mission name (in the title).
    description : str or None
        Subtitle line.
    synthetic : bool
        Whether the mission's telemetry was synthesised from a scenario. For a real flight
        the ``scorecard`` section is kept (the section list is the same for every
        mission) and states that there is no truth to compare with.
    footer : str or None
        Footer line (no timestamp is added implicitly).
    """
    rep = Report(f"postflight report: {mission}", subtitle=description, footer=footer)
    for ident, title in SECTIONS:
        rep.section(ident, title)
    if not synthetic:
        rep["scorecard"].note("Real flight: there is no scenario truth, so no scorecard.")
    return rep


# ----------------------------------------------------------------------------- provenance


def provenance_info(*, config=None, inputs=(), run_date: str | None = None) -> dict:
    """Collect the provenance dict consumed by :func:`add_provenance`.

    Parameters
    ----------
    config : dict or None
        Configuration whose hash is recorded.
    inputs : iterable of path-like
        Input files whose SHA-256 is recorded (by base name).
    run_date : str or None
        Run date to state (ISO 8601). ``None`` records ``"not recorded"``, keeping the
        report reproducible; pass e.g. ``SOURCE_DATE_EPOCH`` converted to a date.

    Returns
    -------
    dict
        Keys ``postflight_version``, ``git_commit``, ``config_hash``, ``input_hashes``
        (dict), ``software_versions`` (dict), ``run_date``.
    """
    from ..provenance import provenance, software_versions

    info = dict(provenance(config, inputs))
    info["input_hashes"] = json.loads(info["input_hashes"])
    info["software_versions"] = software_versions()
    info["run_date"] = run_date if run_date is not None else "not recorded"
    return info


_PROV_LABELS = {
    "postflight_version": "postflight version",
    "git_commit": "git commit",
    "config_hash": "config hash",
    "run_date": "run date",
}


def add_provenance(section: Section, info: dict) -> Section:
    """Fill a section with a provenance dict (as from :func:`provenance_info`).

    Scalars (package version, git commit, config hash, run date, anything else) go in one
    key/value table; ``input_hashes`` (a dict, or its JSON string as stamped in NetCDF
    attributes) and ``software_versions`` get a table each. Keys are sorted inside each
    table, so the output does not depend on dict order.

    Parameters
    ----------
    section : Section
        Section to fill (usually the report's ``provenance`` section).
    info : dict
        Provenance mapping, e.g. from :func:`provenance_info`.

    Returns
    -------
    Section
        ``section``.
    """
    info = dict(info)
    hashes = info.pop("input_hashes", {})
    if isinstance(hashes, str):
        hashes = json.loads(hashes) if hashes else {}
    versions = info.pop("software_versions", {})
    first = [k for k in _PROV_LABELS if k in info]
    rest = sorted(k for k in info if k not in _PROV_LABELS)
    scalars = {_PROV_LABELS.get(k, k.replace("_", " ")): info[k] for k in first + rest}
    section.key_values(scalars, caption="Run", id="provenance-run", mono=True)
    section.table([{"input": k, "sha256": v} for k, v in sorted(hashes.items())],
                  columns=["input", "sha256"], caption="Input hashes (SHA-256)", id="provenance-inputs")
    section.table([{"package": k, "version": v} for k, v in sorted(versions.items())],
                  columns=["package", "version"], caption="Software versions", id="provenance-software")
    return section
