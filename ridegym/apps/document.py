"""A report as a list of blocks, rendered to Markdown and to self-contained HTML from the same blocks.

The robust-seat report and the reproduction report build one :class:`Document`
each; ``to_markdown`` and ``to_html`` render the same blocks, so the two files
always carry the same text, tables and figures.
"""

from __future__ import annotations

import base64
import html
import os
from collections.abc import Sequence
from dataclasses import dataclass, field

_MARK_CLASS = {"PASS": "pass", "FAIL": "fail"}


@dataclass
class Document:
    """Blocks in reading order: ("h", level, text), ("p", text), ("table", head, body),
    ("list", items), ("img", file name), ("a", text before, link text, href). A list item is a text, or (mark, text) with a
    mark such as PASS, FAIL or info shown in bold."""

    title: str
    blocks: list[tuple] = field(default_factory=list)

    def heading(self, text: str, level: int = 2) -> None:
        self.blocks.append(("h", level, text))

    def para(self, text: str) -> None:
        self.blocks.append(("p", text))

    def table(self, head: Sequence[str], body: Sequence[Sequence[str]]) -> None:
        self.blocks.append(("table", list(head), [list(r) for r in body]))

    def bullets(self, items: Sequence[str | tuple[str, str]]) -> None:
        self.blocks.append(("list", list(items)))

    def image(self, name: str) -> None:
        self.blocks.append(("img", name))

    def link(self, text: str, href: str, before: str = "") -> None:
        """A paragraph ``before`` followed by a link (to a file beside the report)."""
        self.blocks.append(("a", before, text, href))

    # ------------------------------------------------------------ rendering
    def to_markdown(self) -> str:
        out = [f"# {self.title}", ""]
        for b in self.blocks:
            kind = b[0]
            if kind == "h":
                out += ["#" * b[1] + " " + b[2], ""]
            elif kind == "p":
                out += [b[1], ""]
            elif kind == "table":
                head, body = b[1], b[2]
                out += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
                out += ["| " + " | ".join(r) + " |" for r in body] + [""]
            elif kind == "list":
                out += [f"* **{it[0]}** {it[1]}" if isinstance(it, tuple) else f"* {it}" for it in b[1]] + [""]
            elif kind == "img":
                out += [f"![{b[1]}]({b[1]})", ""]
            elif kind == "a":
                out += [f"{b[1]}[{b[2]}]({b[3]})", ""]
        return "\n".join(out).rstrip() + "\n"

    def to_html(self, folder: str) -> str:
        """Self-contained HTML: the figures (PNG files in ``folder``) are inlined."""
        esc = html.escape
        out = ["<!DOCTYPE html><html><head><meta charset='utf-8'>", f"<title>{esc(self.title)}</title>",
               "<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222;line-height:1.4}"
               "table{border-collapse:collapse;font-size:0.8em;margin:1em 0;max-width:100%}td,th{border:1px solid #ccc;"
               "padding:3px 5px;text-align:right}th{background:#f3f3f3}"
               "td:first-child{text-align:left}img{max-width:100%}.pass{color:#1a7f37}.fail{color:#c62828}"
               "</style></head><body>", f"<h1>{esc(self.title)}</h1>"]
        for b in self.blocks:
            kind = b[0]
            if kind == "h":
                out.append(f"<h{b[1]}>{esc(b[2])}</h{b[1]}>")
            elif kind == "p":
                out.append(f"<p>{esc(b[1])}</p>")
            elif kind == "table":
                h = "".join(f"<th>{esc(x)}</th>" for x in b[1])
                body = "".join("<tr>" + "".join(f"<td>{esc(x)}</td>" for x in r) + "</tr>" for r in b[2])
                out.append(f"<table><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>")
            elif kind == "list":
                items = []
                for it in b[1]:
                    if isinstance(it, tuple):
                        cls = _MARK_CLASS.get(it[0], "")
                        items.append(f"<li><b class='{cls}'>{esc(it[0])}</b> {esc(it[1])}</li>")
                    else:
                        items.append(f"<li>{esc(it)}</li>")
                out.append("<ul>" + "".join(items) + "</ul>")
            elif kind == "a":
                out.append(f'<p>{esc(b[1])}<a href="{esc(b[3])}">{esc(b[2])}</a></p>')
            elif kind == "img":
                with open(os.path.join(folder, b[1]), "rb") as f:
                    data = base64.b64encode(f.read()).decode()
                out.append(f'<img alt="{esc(b[1])}" src="data:image/png;base64,{data}">')
        out.append("</body></html>")
        return "\n".join(out) + "\n"


__all__ = ["Document"]
