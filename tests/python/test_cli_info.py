"""`raybench list`, `--help` on every command and `trace --stats`."""

import json

import pytest

from formats import read_mesh

COMMANDS = ["list", "gen", "rays", "trace"]


def test_list_shows_brute_with_its_kernel_parameter(cli):
    out = cli("list").stdout
    brute = [line for line in out.splitlines() if "brute" in line]
    assert brute, out
    assert "kernel" in out
    for kernel in ("mt", "wt", "mt64"):
        assert kernel in out


def test_top_level_help_names_every_command(cli):
    result = cli("--help")
    for command in COMMANDS:
        assert command in result.stdout


@pytest.mark.parametrize("command", COMMANDS)
def test_help_works_on_every_command(cli, command):
    result = cli(command, "--help")
    assert result.stdout.strip() and result.stderr == ""
    if command == "trace":
        for flag in ("--mesh", "--rays", "--accel", "--query", "--out", "--stats"):
            assert flag in result.stdout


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
