"""DESIGN.md against what the real program writes: every counter, entry field
and context key of a `raybench bench` result, every key of `trace --stats`
and every flag of every command is in the document's tables (and the
counters and stats keys it lists are written).

A table is read as the rows between a section's heading (a line equal to it)
and the next heading of the same or a higher level, outside code fences; the
names are the backticked words of a row's first cell."""

import json
import re
import subprocess

import pytest

from conftest import REPO

DESIGN = REPO / "DESIGN.md"

# Every counter at once: a counting structure with an SAH cost (bvh), one
# without (brute), one that cannot count (embree), both queries, a simplified
# mesh (the hit-distance counters), repetitions (the aggregates) and needs.
SWEEP = """
[run]
accels = ["brute", "bvh", "embree"]
queries = ["closest", "any"]
repetitions = 2
build_repetitions = 1
min_time = 0.01

[[scene]]
name = "ball"
generator = "sphere"
tris = 400
ray_count = 200
seed = 3
simplify = [1, 0.5]
needs = { query = "closest", max_error = 0.01 }
"""


def _heading_level(line):
    m = re.match(r"(#+) ", line)
    return len(m.group(1)) if m else 0


def section(heading):
    """The lines under `heading`, up to the next heading of its level or above."""
    lines = DESIGN.read_text(encoding="utf-8").splitlines()
    fenced = False
    for i, line in enumerate(lines):
        if line.startswith("```"):
            fenced = not fenced
        if fenced or line != heading:
            continue
        level, out, inner = _heading_level(line), [], False
        for rest in lines[i + 1:]:
            if rest.startswith("```"):
                inner = not inner
            if not inner and 0 < _heading_level(rest) <= level:
                break
            out.append(rest)
        return out
    pytest.fail(f"{DESIGN} has no section {heading!r}", pytrace=False)


def rows(heading):
    """The table rows of a section as lists of cells ('\\|' is a literal bar)."""
    out = []
    for line in section(heading):
        if not line.startswith("|"):
            continue
        cells = [c.replace("\x00", "|") for c in line.replace("\\|", "\x00").strip().strip("|").split("|")]
        if re.fullmatch(r"[\s:-]*", cells[0]):
            continue  # the header's separator
        out.append(cells)
    return out


def first_column(heading):
    return {name for row in rows(heading) for name in re.findall(r"`([^`]+)`", row[0])}


def documented(names):
    """A predicate for a key: listed, or matching a listed `prefix:<placeholder>`."""
    patterns = [re.compile(re.sub(r"<[^>]+>", ".+", re.escape(n).replace("\\<", "<").replace("\\>", ">")) + r"\Z")
                for n in names]
    return lambda key: any(p.match(key) for p in patterns)


@pytest.fixture(scope="module")
def results(raybench_bin, tmp_path_factory):
    """A run that writes every counter (--instructions too)."""
    tmp = tmp_path_factory.mktemp("design_bench")
    (tmp / "sweep.toml").write_text(SWEEP)
    subprocess.run([str(raybench_bin), "bench", "--config", str(tmp / "sweep.toml"), "--out", str(tmp / "results.json"),
                    "--cache", str(tmp / "cache"), "--instructions"], check=True, capture_output=True)
    return json.loads((tmp / "results.json").read_text())


def test_every_counter_and_entry_field_is_documented(results):
    counters, fields = first_column("### Counters"), first_column("### Fields of a benchmark entry")
    written = {key for entry in results["benchmarks"] for key in entry}
    assert sorted(written - counters - fields) == [], f"written by raybench bench, not listed in {DESIGN}"
    # Counters the document lists must exist: this sweep writes every one.
    assert sorted(counters - written) == [], f"listed in {DESIGN}'s counters, not written by raybench bench"


def test_every_context_key_is_documented(results):
    is_documented = documented(first_column("### Context"))
    undocumented = sorted(k for k in results["context"] if not is_documented(k))
    assert undocumented == [], f"context keys written by raybench bench, not listed in {DESIGN}"


def test_the_raybench_block_is_the_documented_one(results):
    """The results' `raybench` object: its keys, and each accelerator's."""
    block = results["raybench"]
    assert sorted(block) == sorted(first_column("#### `raybench` block: top level"))
    traits = first_column("#### `raybench` block: an accelerator")
    assert block["accelerators"], "the sweep names accelerators"
    for spec, entry in block["accelerators"].items():
        assert sorted(entry) == sorted(traits), spec
    assert block["scenes"]["ball"]["needs"], "the sweep's scene declares needs"
    # mesh_sha256 and mesh_triangles are only for scenes from a mesh file (test_bench checks them).
    assert sorted(block["scenes"]["ball"]) == sorted(set(first_column("#### `raybench` block: a scene"))
                                                     - {"mesh_sha256", "mesh_triangles"})


def test_trace_stats_keys_are_the_documented_ones_in_order(cli, tmp_path):
    mesh, rays = tmp_path / "m.ply", tmp_path / "r.csv"
    cli("gen", "sphere", "--tris", 200, "--out", mesh)
    cli("rays", "random", "--mesh", mesh, "--count", 50, "--out", rays)
    table = [re.findall(r"`([^`]+)`", row[0])[0] for row in rows("### `trace --stats` keys")
             if re.findall(r"`([^`]+)`", row[0])]
    for spec in ["bvh", "brute", "embree", "cgal"]:
        stats = tmp_path / f"{spec}.json"
        cli("trace", "--mesh", mesh, "--rays", rays, "--accel", spec, "--out", tmp_path / "h.csv", "--stats", stats)
        keys = list(json.loads(stats.read_text()))
        assert sorted(set(keys) - set(table)) == [], f"trace --stats ({spec}) writes keys {DESIGN} does not list"
        # In the documented order. Optional: sah_cost (bvh has it), and the
        # tree's shape, which Embree does not expose (left out, not 0).
        assert keys == [k for k in table if k in keys], spec
        if spec == "bvh":
            assert keys == table
        shape = {"nodes", "leaves", "max_depth", "triangle_references"}
        assert shape.isdisjoint(keys) if spec == "embree" else shape <= set(keys), (spec, keys)


def test_every_flag_of_every_command_is_documented(cli):
    top = cli("--help").stdout
    commands = re.findall(r"^  (\w+) {2,}", top.split("Subcommands:")[1], re.M)
    assert "bench" in commands and "list" in commands
    for command in commands:
        flags = set(re.findall(r"^\s+(?:-\w,)?(--[a-z][a-z-]*)", cli(command, "--help").stdout, re.M)) - {"--help"}
        heading = f"### `raybench {command}`"
        listed = {n for n in first_column(heading) if n.startswith("--")} if flags else set()
        if not flags:
            section(heading)  # the command is documented, even without flags
        assert sorted(flags - listed) == [], f"raybench {command} has flags {DESIGN} does not list"
        assert sorted(listed - flags) == [], f"{DESIGN} lists flags raybench {command} does not have"


def test_the_reports_counter_table_is_the_documented_one():
    from reports.model import COUNTERS
    assert sorted(COUNTERS) == sorted(first_column("### Counters")), "reports/model.py's COUNTERS against DESIGN.md"


def test_every_flag_of_every_reports_command_is_documented():
    import argparse

    from reports.__main__ import parser
    commands = next(a for a in parser()._actions if isinstance(a, argparse._SubParsersAction)).choices
    assert {"build", "compare", "history", "trial", "advise", "merge", "table"} <= set(commands)
    for name, sub in commands.items():
        flags = {s for a in sub._actions for s in a.option_strings if s.startswith("--")} - {"--help"}
        listed = {n for n in first_column(f"#### `python3 -m reports {name}`") if n.startswith("--")}
        assert sorted(flags - listed) == [], f"python3 -m reports {name} has flags {DESIGN} does not list"
        assert sorted(listed - flags) == [], f"{DESIGN} lists flags python3 -m reports {name} does not have"
