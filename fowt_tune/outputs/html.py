"""report.html: report.md as one self-contained HTML file, figures inline (base64 PNG).

Only the Markdown that :mod:`fowt_tune.outputs.report` writes is converted (headings, lists,
pipe tables, paragraphs, ``code``, **bold**, images); every text is HTML-escaped. An image
``![title](file.png)`` is read from the report's folder and embedded as a ``data:`` URI, so the
file can be mailed or archived on its own.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

_IMAGE = re.compile(r"^!\[(?P<alt>[^\]]*)\]\((?P<src>[^)]+)\)$")
_CODE = re.compile(r"`([^`]+)`")
_BOLD = re.compile(r"\*\*([^*]+)\*\*")

STYLE = ("body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1200px;margin:2em "
         "auto;padding:0 1em;line-height:1.4;color:#222}table{border-collapse:collapse;"
         "font-size:0.85em;margin:0.5em 0}td,th{border:1px solid #bbb;padding:2px 6px;"
         "text-align:right}th{background:#eee}code{background:#f3f3f3;padding:0 2px}"
         "img{max-width:100%;height:auto;border:1px solid #ddd}")


def _inline(text: str) -> str:
    text = html.escape(text, quote=False)
    text = _CODE.sub(r"<code>\1</code>", text)
    return _BOLD.sub(r"<strong>\1</strong>", text)


def _cells(line: str) -> list:
    # a backslash-escaped bar is a literal one inside a cell (GitHub's table syntax)
    inner = line.strip()[1:-1] if line.strip().endswith("|") else line.strip()[1:]
    return [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", inner)]


def _image(alt: str, src: str, folder: Path, images: dict) -> str:
    path = Path(src)
    path = path if path.is_absolute() else folder / path
    raw = images[src] if src in images else path.read_bytes()
    data = base64.b64encode(raw).decode("ascii")
    return (f'<figure><img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{html.escape(alt)}</figcaption></figure>")


def markdown_to_html(text: str, folder, title: str = "fowt-tune report", images=None) -> str:
    """report.md text as a self-contained HTML page.

    Parameters
    ----------
    text : str
        report.md.
    folder : str or Path
        The report's folder (images are resolved from it).
    title : str
        The page title.
    images : dict of str -> bytes, optional
        PNG bytes of images not written yet, by the name the text links them with.

    Returns
    -------
    str

    Raises
    ------
    OSError
        An image the report links to cannot be read.
    """
    folder = Path(folder)
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
           f"<title>{html.escape(title)}</title><style>{STYLE}</style></head><body>"]
    lines = text.splitlines()
    i, n = 0, len(lines)
    paragraph = []

    def flush():
        if paragraph:
            out.append("<p>" + _inline(" ".join(paragraph)) + "</p>")
            paragraph.clear()

    while i < n:
        line = lines[i].rstrip()
        stripped = line.strip()
        if not stripped or stripped.startswith("<!--"):
            flush()
            i += 1
            continue
        heading = re.match(r"^(#{1,6})\s+(.*)$", stripped)
        image = _IMAGE.match(stripped)
        if heading:
            flush()
            level = len(heading.group(1))
            out.append(f"<h{level}>{_inline(heading.group(2))}</h{level}>")
        elif image:
            flush()
            out.append(_image(image.group("alt"), image.group("src"), folder, images or {}))
        elif stripped.startswith("|") and i + 1 < n and set(lines[i + 1].strip()) <= set("|-: "):
            flush()
            rows = ["<table><thead><tr>" + "".join(f"<th>{_inline(c)}</th>"
                                                  for c in _cells(stripped)) + "</tr></thead>"
                    "<tbody>"]
            i += 2
            while i < n and lines[i].strip().startswith("|"):
                rows.append("<tr>" + "".join(f"<td>{_inline(c)}</td>"
                                             for c in _cells(lines[i])) + "</tr>")
                i += 1
            out.append("".join(rows) + "</tbody></table>")
            continue
        elif stripped.startswith("- "):
            flush()
            items = []
            while i < n and lines[i].strip().startswith("- "):
                items.append(f"<li>{_inline(lines[i].strip()[2:])}</li>")
                i += 1
            out.append("<ul>" + "".join(items) + "</ul>")
            continue
        else:
            paragraph.append(stripped)
        i += 1
    flush()
    out.append("</body></html>")
    return "\n".join(out) + "\n"
