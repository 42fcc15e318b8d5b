"""The stability page: DIR/stability.html from the JSON `raybench stability
--out` writes, a matrix of cases x configurations whose cell is the number of
wrong answers (leaks + false hits + wrong primitives), green where there are
none, with each case's description and the property it checks."""

from __future__ import annotations

import json
from pathlib import Path

from .model import ResultsError, compiled_commit, wrong_answers
from .page import e, page

CASE_KEYS = ("id", "name", "description", "property", "rays", "results")
RESULT_KEYS = ("configuration", "rays", "misses", "false_hits", "wrong_prim", "self_hits", "traversal_misses",
               "traversal_mismatches", "max_t_error_ulps", "trace_seconds", "error")

STYLE = """
td.cell { text-align: right; font-variant-numeric: tabular-nums; min-width: 2.5em; }
td.ok { background: #d7f0d2; } td.few { background: #ffe9a8; } td.many { background: #f7b5b0; }
td.failed { background: #b00020; color: white; }
th.config { writing-mode: vertical-rl; transform: rotate(180deg); white-space: nowrap; font-weight: normal; }
"""


def load_stability(path):
    """The stability JSON, checked for what the page reads; ResultsError names
    the file and the first thing missing."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise ResultsError(f"{path}: cannot read stability results ({err})") from None
    if not isinstance(data, dict) or not isinstance(data.get("configurations"), list) or not isinstance(
            data.get("cases"), list):
        raise ResultsError(f"{path}: not a stability file (expected 'configurations' and 'cases')")
    for i, case in enumerate(data["cases"]):
        missing = [k for k in CASE_KEYS if k not in case]
        if missing:
            raise ResultsError(f"{path}: case {i} has no '{missing[0]}'")
        if len(case["results"]) != len(data["configurations"]):
            raise ResultsError(f"{path}: case {case['id']} has {len(case['results'])} results for "
                               f"{len(data['configurations'])} configurations")
        for r in case["results"]:
            missing = [k for k in RESULT_KEYS if k not in r]
            if missing:
                raise ResultsError(f"{path}: case {case['id']}, {r.get('configuration', '?')}: no '{missing[0]}'")
    return data


def cell(result, rays):
    if result["error"] is not None:
        return f"<td class=\"cell failed\" title=\"{e(result['error'])}\">error</td>"
    n = wrong_answers(result)
    level = "ok" if n == 0 else "few" if n <= 0.01 * rays else "many"
    title = (f"{result['configuration']}: {result['misses']} leaks, {result['false_hits']} false hits, "
             f"{result['wrong_prim']} wrong primitives, {result['self_hits']} self-hits, traversal misses "
             f"{'-' if result['traversal_misses'] is None else result['traversal_misses']}, "
             f"max t error {result['max_t_error_ulps']:.3g} ulps")
    return f"<td class=\"cell {level}\" title=\"{e(title)}\">{n}</td>"


def matrix(data):
    configs = data["configurations"]
    head = "<tr><th>case</th>" + "".join(f"<th class=\"config\">{e(c)}</th>" for c in configs) + "</tr>"
    rows = []
    for case in data["cases"]:
        rows.append(f"<tr><th>{e(case['id'])} {e(case['name'])}</th>"
                    + "".join(cell(r, case["rays"]) for r in case["results"]) + "</tr>")
    return f"<div class=\"scroll\"><table class=\"stability\">{head}{''.join(rows)}</table></div>"


def totals_table(data):
    head = ("<tr><th>configuration</th><th>leaks</th><th>false hits</th><th>wrong primitive</th>"
            "<th>traversal misses</th><th>other differences from brute force</th><th>self-hits</th><th>max t error (ulps)</th><th>Mrays/s</th></tr>")
    rows = []
    for k, config in enumerate(data["configurations"]):
        results = [case["results"][k] for case in data["cases"]]
        trav = [r["traversal_misses"] for r in results if r["traversal_misses"] is not None]
        diff = [r["traversal_mismatches"] for r in results if r["traversal_mismatches"] is not None]
        rays = sum(r["rays"] for r in results)
        time = sum(r["trace_seconds"] for r in results)
        cells = [sum(r["misses"] for r in results), sum(r["false_hits"] for r in results),
                 sum(r["wrong_prim"] for r in results), sum(trav) if trav else "-", sum(diff) if diff else "-",
                 sum(r["self_hits"] for r in results), f"{max(r['max_t_error_ulps'] for r in results):.3g}",
                 f"{rays / time / 1e6:.3g}" if time else "-"]
        rows.append(f"<tr><td>{e(config)}</td>" + "".join(f"<td class=\"num\">{c}</td>" for c in cells) + "</tr>")
    return f"<div class=\"scroll\"><table>{head}{''.join(rows)}</table></div>"


def cases_table(data):
    head = ("<tr><th>case</th><th>what</th><th>property checked</th><th>triangles</th><th>rays</th>"
            "<th>multi-hit rays</th></tr>")
    rows = "".join(
        f"<tr><td>{e(c['id'])} {e(c['name'])}</td><td>{e(c['description'])}</td><td>{e(c['property'])}</td>"
        f"<td class=\"num\">{c.get('triangles', '')}</td><td class=\"num\">{c['rays']}</td>"
        f"<td class=\"num\">{c.get('multi_hit_rays', '')}</td></tr>" for c in data["cases"])
    return f"<table>{head}{rows}</table>"


def stability_page(data):
    context = data.get("context", {})
    body = [
        f"<style>{STYLE}</style>",
        "<h1>Numerical stability</h1>",
        "<p><a href=\"index.html\">Back to the report</a></p>",
        f"<p>Size {e(str(data.get('size', '?')))}; reference {e(str(data.get('reference', '?')))}; "
        f"CPU {e(str(context.get('cpu_model', '?')))}; commit {e(compiled_commit(context))}; "
        f"Embree ISA {e(str(context.get('embree_isa', '?')))} (native; a configuration may name another). "
        f"{e(str(data.get('tie_rule', '')))}. Interval: {e(str(data.get('interval', '')))}.</p>",
        "<h2 id=\"matrix\">Wrong answers per case and configuration</h2>",
        "<p class=\"caption\">Each cell counts leaks (expected hits missed) + false hits + wrong primitives; "
        "green is none, amber at most 1% of the case's rays, red more. Hover a cell for the details.</p>",
        matrix(data),
        "<h2 id=\"totals\">Per configuration</h2>",
        "<p class=\"caption\">Traversal misses: rays brute force with the same kernel hits and the structure "
        "misses (- where there is no same-kernel brute force). Self-hits: case 10's secondary rays hitting their "
        "own triangle.</p>",
        totals_table(data),
        "<h2 id=\"cases\">The cases</h2>",
        cases_table(data),
    ]
    return page("raybench stability", "\n".join(body))


def write_stability_page(json_path, folder: Path):
    (Path(folder) / "stability.html").write_text(stability_page(load_stability(json_path)), encoding="utf-8")
