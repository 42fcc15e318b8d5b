"""`raybench list`, `--help` on every command and on the nightly script, and `trace --stats`."""

import json
import subprocess

import pytest

from conftest import REPO
from formats import read_mesh

# The commands of the contract that exist so far; `--help` is checked on
# every command the program lists, these included.
COMMANDS = ["list", "gen", "rays", "trace", "bench"]


def listed_commands(help_text):
    """The names under CLI11's "Subcommands:" heading."""
    lines = help_text.split("Subcommands:", 1)[1].splitlines()[1:]
    return [line.split()[0] for line in lines if line.startswith("  ") and line.split()]


def test_list_shows_brute_with_its_kernel_parameter(cli):
    out = cli("list").stdout
    brute = [line for line in out.splitlines() if "brute" in line]
    assert brute, out
    assert "kernel" in out
    for kernel in ("mt", "wt", "mt64"):
        assert kernel in out


def test_help_works_on_every_command(cli):
    top = cli("--help").stdout
    commands = listed_commands(top)
    assert set(COMMANDS) <= set(commands), f"--help lists {commands}"
    for command in commands:
        result = cli(command, "--help")
        assert "Usage" in result.stdout and result.stderr == "", command
    trace_help = cli("trace", "--help").stdout
    for flag in ("--mesh", "--rays", "--accel", "--query", "--out", "--stats"):
        assert flag in trace_help


def test_trace_stats_file(cli, tmp_path):
    mesh, rays = tmp_path / "soup.obj", tmp_path / "rays.csv"
    cli("gen", "soup", "--tris", 1000, "--out", mesh)
    cli("rays", "random", "--mesh", mesh, "--count", 300, "--out", rays)
    stats_path = tmp_path / "stats.json"
    cli("trace", "--mesh", mesh, "--rays", rays, "--accel", "brute:kernel=wt", "--out", tmp_path / "hits.csv",
        "--stats", stats_path)
    stats = json.loads(stats_path.read_text())
    for key in ("build_seconds", "trace_seconds", "rays", "rays_per_second", "memory_bytes", "spec"):
        assert key in stats, f"stats lacks {key}: {sorted(stats)}"
    assert stats["rays"] == 300
    assert stats["spec"].startswith("brute") and "kernel=wt" in stats["spec"]
    assert stats["build_seconds"] >= 0 and stats["trace_seconds"] > 0
    assert stats["rays_per_second"] == pytest.approx(300 / stats["trace_seconds"], rel=1e-6)
    # Brute force stores at least the triangles themselves (9 floats each).
    assert stats["memory_bytes"] >= len(read_mesh(mesh).triangles) * 9 * 4


def test_the_nightly_script_explains_itself_and_refuses_unknown_arguments():
    nightly = REPO / "scripts" / "nightly"
    r = subprocess.run(["bash", nightly, "--help"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "usage: bash scripts/nightly [--quick] [--instructions] [--help]" in r.stdout
    assert "[nightly]" not in r.stdout  # explained, not run
    r = subprocess.run(["bash", nightly, "--fast"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and r.stderr == "nightly: unknown argument --fast (see --help)\n"
