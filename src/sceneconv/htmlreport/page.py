"""The report page: one HTML file with its style, script and data inline (it works
offline, from a file, with nothing fetched), its pictures as files beside it.

The totals are written here as HTML, every text through :func:`html.escape`; the table is
drawn by the page's script from the rows embedded as JSON in a ``<script
type="application/json">`` element, where ``<``, ``>`` and ``&`` are written as ``\\u003c``
... so that no text (a file named ``</script>...``) can end that element. The page's
Content-Security-Policy allows only its own script, by hash: markup that got in anyway
could not run a script of its own.
"""

from __future__ import annotations

import base64
import hashlib
import json
import time
from html import escape
from importlib import resources
from typing import Any

from sceneconv import __version__
from sceneconv.htmlreport.rows import TEXTURE_MISSING, PageData

#: Unhandled keyword paths listed in the totals (the most common first); the rows have all.
UNHANDLED_SHOWN = 200


def _asset(name: str) -> str:
    return (resources.files("sceneconv.htmlreport") / name).read_text(encoding="utf-8")


def json_for_script(doc: Any) -> str:
    """``doc`` as JSON that is safe inside a ``<script>`` element: no ``<``, ``>`` or
    ``&`` (nor the line separators old parsers end a line at) appears as such."""
    text = json.dumps(doc, ensure_ascii=False, separators=(",", ":"))
    for ch, esc in (("<", "\\u003c"), (">", "\\u003e"), ("&", "\\u0026"),
                    ("\u2028", "\\u2028"), ("\u2029", "\\u2029")):
        text = text.replace(ch, esc)
    return text


def _card(value: Any, label: str, status: str | None = None) -> str:
    body = f"<b>{escape(str(value))}</b><span>{escape(label)}</span>"
    if status is None:
        return f'<div class="card">{body}</div>'
    return (f'<button type="button" class="card" data-filter="f-status" '
            f'data-value="{escape(status)}">{body}</button>')


def totals_html(data: PageData) -> str:
    """The top of the page: files by status (each a button that filters on it), the sums
    of the counts, problems by code, missing textures and the unhandled keyword paths."""
    t = data.totals
    cards = [_card(t["files"], "files")]
    cards += [_card(n, s, s) for s, n in sorted(t["status"].items())]
    cards.append(_card(f"{t['seconds']:.1f} s", "conversion time"))
    # (statistics are snake_case keys, as JSON keys go; a person reads them with spaces)
    cards += [_card(t["stats"][c], c.replace("_", " ")) for c in data.columns]
    cards.append(_card(t["textures"], f"missing textures in {t['texture_files']} files"))
    if t["textures_found"]:
        cards.append(_card(t["textures_found"], "textures found"))
    out = [f'<div class="cards">{"".join(cards)}</div>', '<div class="side">']
    codes = sorted(t["codes"].items(), key=lambda kv: (-kv[1]["problems"], kv[0]))
    rows = "".join(
        f'<tr><td><button type="button" class="linkish" data-filter="f-code" '
        f'data-value="{escape(code)}">{escape(code)}</button>'
        f'{" (missing textures)" if code == TEXTURE_MISSING else ""}</td>'
        f'<td class="n">{v["problems"]}</td><td class="n">{v["files"]}</td></tr>'
        for code, v in codes)
    out.append('<div><h2>Problems by code</h2>' + (
        f'<div class="scroll"><table class="small" id="codes"><tr><th>code</th><th>problems</th>'
        f'<th>files</th></tr>{rows}</table></div>' if rows else "<p>none</p>") + "</div>")
    unhandled = sorted(t["unhandled"].items(), key=lambda kv: (-kv[1]["files"], kv[0]))
    rows = "".join(f'<tr><td>{escape(path)}</td><td class="n">{v["count"]}</td>'
                   f'<td class="n">{v["files"]}</td></tr>'
                   for path, v in unhandled[:UNHANDLED_SHOWN])
    more = (f"<p>and {len(unhandled) - UNHANDLED_SHOWN} more (see each file's details)</p>"
            if len(unhandled) > UNHANDLED_SHOWN else "")
    out.append('<div><h2>Keyword paths no plugin handled</h2>' + (
        f'<div class="scroll"><table class="small" id="unhandled"><tr><th>path</th><th>count</th>'
        f'<th>files</th></tr>{rows}</table></div>{more}' if rows else "<p>none</p>") + "</div>")
    out.append("</div>")
    return "\n".join(out)


def render(data: PageData, where: str) -> str:
    """The whole page for the output folder ``where`` (shown in its title)."""
    script = _asset("page.js")
    digest = base64.b64encode(hashlib.sha256(script.encode("utf-8")).digest()).decode()
    csp = ("default-src 'none'; img-src 'self' file: data:; style-src 'unsafe-inline'; "
           f"script-src 'sha256-{digest}'")
    made = time.strftime("%Y-%m-%d %H:%M:%S")
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="{escape(csp)}">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>sceneconv report: {escape(where)}</title>
<style>
{_asset("page.css")}
</style>
</head>
<body>
<header>
<h1>sceneconv report <span class="where">{escape(where)}</span></h1>
<p class="made">built {escape(made)} by sceneconv {escape(__version__)} from the records in
.sceneconv/reports; <code>sceneconv report</code> rebuilds it</p>
</header>
<section id="totals">
{totals_html(data)}
</section>
<section id="controls">
<label>status <select id="f-status"></select></label>
<label>problem code <select id="f-code"></select></label>
<label>folder <select id="f-folder"></select></label>
<label>name contains <input id="f-text" type="search"></label>
<label>rows per page <select id="f-size"><option>50</option><option selected>100</option>
<option>250</option><option>1000</option></select></label>
<span id="shown"></span>
</section>
<table id="files"><thead><tr></tr></thead><tbody></tbody></table>
<nav id="pager"><button type="button" id="prev">previous</button><span id="page"></span>
<button type="button" id="next">next</button></nav>
<div id="lightbox" hidden><img alt=""><p></p></div>
<noscript><p>The table needs JavaScript; the totals above do not.</p></noscript>
<script type="application/json" id="report-data">{json_for_script(data.to_dict())}</script>
<script>{script}</script>
</body>
</html>
"""
