"""What every page of the report shares: the HTML frame with its style and
the script that sorts tables, sortable tables, and saving a figure with the
series it shows. The pages themselves (html, history, stability) import it."""

from __future__ import annotations

import html
import json
from pathlib import Path

from matplotlib.ticker import LogLocator

from .plots.panels import series

STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1500px; padding: 0 1em; color: #222; }
h1 { margin-bottom: 0.2em; } h2 { margin-top: 1.6em; border-bottom: 1px solid #ddd; padding-bottom: 0.2em; }
nav { display: flex; flex-wrap: wrap; gap: 0.3em 1.2em; }
.scroll { overflow-x: auto; }
table { border-collapse: collapse; font-size: 0.85em; }
th, td { border: 1px solid #ddd; padding: 0.25em 0.5em; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
th.sort { cursor: pointer; background: #f4f4f4; user-select: none; }
th.sort[aria-sort=ascending]::after { content: " \\25B2"; } th.sort[aria-sort=descending]::after { content: " \\25BC"; }
table.context th { background: #f4f4f4; width: 12em; }
img { max-width: 100%; height: auto; border: 1px solid #eee; }
.note { background: #fff8e1; border-left: 4px solid #f0b400; padding: 0.5em 1em; }
.warning { background: #fdecea; border-left: 4px solid #d93025; padding: 0.5em 1em; }
.caption { color: #555; margin: 0.3em 0 0.6em; }
.swatch { display: inline-block; width: 0.9em; height: 0.9em; margin: 0 0.3em 0 1em; vertical-align: -0.1em; }
.regression, td.flagged { color: #b00020; font-weight: bold; } .improvement { color: #1b7a1b; }
"""

# Click a header to sort by it; numbers sort by their data-v value.
SORT_JS = """
document.querySelectorAll("table.sortable").forEach(function (table) {
  table.querySelectorAll("th.sort").forEach(function (th, col) {
    th.addEventListener("click", function () {
      var asc = th.getAttribute("aria-sort") !== "ascending";
      table.querySelectorAll("th.sort").forEach(function (h) { h.removeAttribute("aria-sort"); });
      th.setAttribute("aria-sort", asc ? "ascending" : "descending");
      var body = table.tBodies[0], rows = Array.from(body.rows);
      var key = function (r) { var c = r.cells[col]; return c.dataset.v !== undefined ? parseFloat(c.dataset.v) : c.textContent; };
      rows.sort(function (a, b) {
        var x = key(a), y = key(b);
        if (typeof x === "number" && isNaN(x) !== isNaN(y)) return isNaN(x) ? 1 : -1;  // blanks last, either way
        var d = typeof x === "number" ? x - y : String(x).localeCompare(y);
        return asc ? d : -d;
      });
      rows.forEach(function (r) { body.appendChild(r); });
    });
  });
});
"""

e = html.escape


def page(title, body):
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{e(title)}</title>"
            f"<style>{STYLE}</style></head>\n<body>\n{body}\n<script>{SORT_JS}</script>\n</body></html>\n")


# How a sortable table shows a column: TEXT as it is, a number with four
# significant digits, a count in full with thousands separators.
TEXT, NUMBER, COUNT = None, "{:.4g}", "{:,.0f}"


def sortable_table(columns, rows, table_id):
    """columns: [(title, TEXT | NUMBER | COUNT[, flag])]; rows: lists of
    values (numbers as floats or None, which shows blank and sorts last).
    flag(value) -> a word, or "" for none: a cell it names is marked
    (class "flagged") and shows the word after its value."""
    head = "".join(f"<th class=\"sort\">{e(t)}</th>" for t, *_ in columns)
    body = []
    for row in rows:
        cells = []
        for (_, shown_as, *flag), v in zip(columns, row):
            if shown_as is not TEXT:
                shown = "" if v is None else shown_as.format(v)
                word = flag[0](v) if flag and v is not None else ""
                kind = "num flagged" if word else "num"
                cells.append(f"<td class=\"{kind}\" data-v=\"{'NaN' if v is None else repr(float(v))}\">"
                             f"{shown}{' ' + e(word) if word else ''}</td>")
            else:
                cells.append(f"<td>{e(str(v))}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (f"<div class=\"scroll\"><table class=\"sortable\" id=\"{table_id}\"><thead><tr>{head}</tr></thead>"
            f"<tbody>{''.join(body)}</tbody></table></div>")


def thin_log_ticks(fig):
    """Minor ticks of every log axis at 2 and 5 of each decade, not at all of
    2..9: a figure's drawing time grows with its ticks (each a tick line, a
    grid line and a label to measure), and eight per decade over a range of
    nine decades made one figure take ten seconds."""
    for ax in fig.axes:
        for axis, scale in ((ax.xaxis, ax.get_xscale()), (ax.yaxis, ax.get_yscale())):
            if scale == "log" and axis.get_transform().base == 10:
                axis.set_minor_locator(LogLocator(subs=(2.0, 5.0)))


def save_figure(fig, folder: Path, stem: str):
    """The PNG and, beside it, the series it shows (for scripts and tests)."""
    thin_log_ticks(fig)
    fig.savefig(folder / f"{stem}.png", dpi=90)
    (folder / f"{stem}.json").write_text(json.dumps({"panels": series(fig)}, indent=1, allow_nan=True))
