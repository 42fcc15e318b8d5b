"""The HTML report: DIR/index.html with the run's context, every plot (PNG
beside it, its series in a JSON file of the same name) and a sortable table
of every benchmark; DIR/history.html when a history database is given. It
opens from disk: no server, no external resources."""

from __future__ import annotations

import html
import json
import os
import shutil
import tempfile
from pathlib import Path

from . import plots
from .load import load_all
from .plots.panels import series
from .style import FAMILY_COLORS, Palette

CONTEXT_KEYS = [
    ("date", "date"), ("host_name", "host"), ("cpu_model", "CPU"), ("num_cpus", "CPUs"),
    ("mhz_per_cpu", "MHz per CPU"), ("caches", "caches"), ("memory_total", "memory"), ("os", "OS"),
    ("machine_fingerprint", "machine fingerprint"), ("load_avg", "load average"),
    ("raybench_commit", "raybench commit (compiled)"), ("raybench_head_at_run", "git HEAD at run time"),
    ("raybench_git_commit", "git HEAD at run time"), ("raybench_compiler", "compiler"),
    ("raybench_cxx_flags", "C++ flags"), ("raybench_build_type", "build type"), ("raybench_isa", "raybench ISA"),
    ("embree_version", "Embree"), ("embree_isa", "Embree ISA (native)"), ("cgal_version", "CGAL"), ("openmesh_version", "OpenMesh"),
    ("sweep_file", "sweep file"), ("sweep_sha256", "sweep SHA-256"), ("shard", "shard"),
    ("raybench_reference", "accuracy reference"),
]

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
.caption { color: #555; margin: 0.3em 0 0.6em; }
.swatch { display: inline-block; width: 0.9em; height: 0.9em; margin: 0 0.3em 0 1em; vertical-align: -0.1em; }
.regression { color: #b00020; font-weight: bold; } .improvement { color: #1b7a1b; }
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
        var x = key(a), y = key(b), d = typeof x === "number" ? (isNaN(x) - isNaN(y)) || x - y : String(x).localeCompare(y);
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


def _context_value(key, value):
    if key == "caches" and isinstance(value, list):
        return ", ".join(f"L{c.get('level')} {c.get('type', '').lower()} {c.get('size', 0) // 1024} KiB"
                         + (f" (shared by {c['num_sharing']})" if c.get("num_sharing", 1) > 1 else "") for c in value)
    if key == "memory_total" and str(value).endswith(" kB") and str(value)[:-3].isdigit():
        return f"{int(str(value)[:-3]) / 2**20:.1f} GiB"
    if isinstance(value, list):
        return ", ".join(f"{v:.2f}" if isinstance(v, float) else str(v) for v in value)
    return str(value)


def context_table(results):
    rows = []
    for key, title in CONTEXT_KEYS:
        values = [r.context.get(key) for r in results]
        if any(v is not None for v in values):
            rows.append(f"<tr><th>{e(title)}</th>" + "".join(
                f"<td>{e(_context_value(key, v)) if v is not None else ''}</td>" for v in values) + "</tr>")
    head = "<tr><th>result file</th>" + "".join(f"<td>{e(os.path.basename(r.path))}</td>" for r in results) + "</tr>"
    return f"<table class=\"context\">{head}{''.join(rows)}</table>"


def sortable_table(columns, rows, table_id):
    """columns: [(title, is_number)]; rows: lists of values (numbers as floats or None)."""
    head = "".join(f"<th class=\"sort\">{e(t)}</th>" for t, _ in columns)
    body = []
    for row in rows:
        cells = []
        for (_, numeric), v in zip(columns, row):
            if numeric:
                shown = "" if v is None else f"{v:.4g}"
                cells.append(f"<td class=\"num\" data-v=\"{'NaN' if v is None else repr(float(v))}\">{shown}</td>")
            else:
                cells.append(f"<td>{e(str(v))}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (f"<div class=\"scroll\"><table class=\"sortable\" id=\"{table_id}\"><thead><tr>{head}</tr></thead>"
            f"<tbody>{''.join(body)}</tbody></table></div>")


BENCHMARK_COLUMNS = [
    ("scene", False), ("triangles", True), ("rays", False), ("spec", False), ("query", False), ("threads", True),
    ("median time (ms)", True), ("repetitions", True), ("rays/s", True), ("build (s)", True), ("memory (MiB)", True),
    ("bytes/triangle", True), ("nodes/ray", True), ("triangles/ray", True), ("SAH cost", True),
    ("error rate", True), ("max rel. t error", True), ("p99 rel. t error", True),
]


def benchmark_row(b):
    mem = b.counter("memory_bytes")
    return [b.scene, b.triangles, b.rays, b.spec, b.query, b.threads, b.median_ms, len(b.real_time_ms),
            b.counter("rays_per_second"), b.counter("build_seconds"), None if mem is None else mem / 2**20,
            b.counter("bytes_per_triangle"), b.counter("nodes_per_ray"), b.counter("tris_per_ray"),
            b.counter("sah_cost"), b.error_rate, b.counter("max_rel_t_error"), b.counter("p99_rel_t_error")]


def save_figure(fig, folder: Path, stem: str):
    """The PNG and, beside it, the series it shows (for scripts and tests)."""
    fig.savefig(folder / f"{stem}.png", dpi=90)
    (folder / f"{stem}.json").write_text(json.dumps({"panels": series(fig)}, indent=1, allow_nan=True))


def plot_sections(benchmarks, palette, folder):
    sections = []
    for p in plots.ALL:
        fig = p.make(benchmarks, palette)
        if fig is None:
            content = f"<p class=\"note\">Not in these results. Provided by {e(p.provided_by)}.</p>"
        else:
            save_figure(fig, folder, p.id)
            content = (f"<p class=\"caption\">{e(p.caption)}</p>"
                       f"<img src=\"{p.id}.png\" alt=\"{e(p.title)}\"> <a href=\"{p.id}.json\">data</a>")
        sections.append((p.id, p.title, content))
    return sections


def family_key(families):
    return "".join(f"<span class=\"swatch\" style=\"background:{FAMILY_COLORS.get(f, '#17becf')}\"></span>{e(f)}"
                   for f in sorted(families))


def index_page(results, benchmarks, sections, has_history, has_stability=False):
    nav = "".join(f"<a href=\"#{sid}\">{e(title)}</a>" for sid, title, _ in sections)
    nav += "<a href=\"#benchmarks\">All benchmarks</a>"
    if has_history:
        nav += "<a href=\"history.html\">History</a>"
    if has_stability:
        nav += "<a href=\"stability.html\">Numerical stability</a>"
    body = [
        "<h1>raybench report</h1>",
        f"<p>{len(benchmarks)} benchmarks from {len(results)} result file{'s' if len(results) != 1 else ''}. "
        f"Colours: {family_key({b.family for b in benchmarks})}</p>",
        f"<nav>{nav}</nav>",
        "<h2 id=\"context\">Run context</h2>", context_table(results),
    ]
    for sid, title, content in sections:
        body += [f"<h2 id=\"{sid}\">{e(title)}</h2>", content]
    body += ["<h2 id=\"benchmarks\">All benchmarks</h2><p class=\"caption\">Click a column to sort.</p>",
             sortable_table(BENCHMARK_COLUMNS, [benchmark_row(b) for b in benchmarks], "all-benchmarks")]
    return page("raybench report", "\n".join(body))


def replace_dir(built: Path, out: Path):
    """Puts a finished folder at out; an existing out is removed only after."""
    old = None
    if out.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
        os.rename(out, old / out.name)
    os.rename(built, out)
    if old:
        shutil.rmtree(old)


def build_report(result_paths, out, history_db=None, stability=None):
    out = Path(out).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    try:
        results, benchmarks = load_all(result_paths)
        palette = Palette(b.spec for b in benchmarks)
        if stability is not None:  # before the plots: a bad file fails fast
            from .stability import write_stability_page

            write_stability_page(stability, tmp)
        sections = plot_sections(benchmarks, palette, tmp)
        if history_db is not None:
            from .history import history_page  # sqlite only when asked for

            (tmp / "history.html").write_text(history_page(history_db, tmp), encoding="utf-8")
        (tmp / "index.html").write_text(index_page(results, benchmarks, sections, history_db is not None,
                                                   stability is not None), encoding="utf-8")
        os.chmod(tmp, 0o755)  # mkdtemp makes it private
        replace_dir(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out
