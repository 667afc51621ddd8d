"""User text shown as text: escaping for viser's markdown elements, and small formatters.

viser renders ``add_markdown`` content as markdown *with HTML*; an explanation a user typed (or a
generated one) must never become markup. :func:`escape_markdown` turns every character that
markdown or HTML would interpret into an entity or a backslash escape, so the browser shows the
characters themselves.
"""

from __future__ import annotations

import json
import re
from datetime import datetime
from typing import Any

# Characters with a meaning anywhere in CommonMark / GFM (emphasis, code, links, tables, headings).
_MD_SPECIAL = set("\\`*_{}[]()#|~!")
_HTML = {"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;"}
_LIST_START = re.compile(r"^(\s*)([-+=]+|\d+[.)])(?=\s|$)")


def _escape_line(line: str) -> str:
    out: list[str] = []
    for ch in line:
        if ch in _HTML:
            out.append(_HTML[ch])
        elif ch in _MD_SPECIAL:
            out.append("\\" + ch)
        elif ch == "\r":
            continue
        else:
            out.append(ch)
    text = "".join(out)
    # a line starting like a list item ("- x", "+ x", "1. x") or a setext underline stays text
    m = _LIST_START.match(text)
    if m:
        marker = m.group(2)
        text = m.group(1) + marker[:-1] + "\\" + marker[-1] + text[m.end():]
    return text


def escape_markdown(text: object) -> str:
    """``text`` as markdown source that displays exactly these characters.

    HTML-significant characters become entities; markdown punctuation is backslash-escaped (list
    markers only at a line start); newlines become hard line breaks so a multi-line text keeps its lines.
    """
    return "  \n".join(_escape_line(line) for line in str(text).split("\n"))


def escape_cell(text: object) -> str:
    """A value for a markdown table cell: escaped, on one line."""
    return escape_markdown(str(text).replace("\r", " ").replace("\n", " "))


def md_table(header: list[str], rows: list[list[Any]]) -> str:
    """A markdown table whose cells are escaped (the header is ours, also escaped)."""
    if not rows:
        return ""
    head = "| " + " | ".join(escape_cell(h) for h in header) + " |"
    sep = "|" + "|".join("---" for _ in header) + "|"
    body = ["| " + " | ".join(escape_cell("" if v is None else v) for v in row) + " |" for row in rows]
    return "\n".join([head, sep, *body])


def when(value: datetime | None) -> str:
    """A timestamp as ``YYYY-MM-DD HH:MM:SS UTC`` ('' for None)."""
    return f"{value:%Y-%m-%d %H:%M:%S} UTC" if value else ""


def short_id(value: str | None, n: int = 8) -> str:
    """The first ``n`` characters of an id."""
    return (value or "")[:n]


def pretty_params(params: str | dict[str, Any] | None) -> dict[str, Any]:
    """The generator's parameters as a dict (JSON text is parsed; junk gives ``{"raw": text}``)."""
    if params is None or params == "":
        return {}
    if isinstance(params, dict):
        return params
    try:
        value = json.loads(params)
    except (TypeError, ValueError):
        return {"raw": str(params)}
    return value if isinstance(value, dict) else {"value": value}


def format_value(value: Any) -> str:
    """A parameter value for display: floats with 4 significant digits, lists compact."""
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    return str(value)
