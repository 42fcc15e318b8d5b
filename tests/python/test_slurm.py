"""Shards on a real cluster engine: a two-task job array of a small sweep plus
the merge job, through scripts/sweep --slurm, on a single-node Slurm cluster
(munge, slurmctld, slurmd from Debian). scripts/test starts that cluster with
scripts/local-slurm and exports its SLURM_CONF; run alone, the test starts one
itself. Where Slurm cannot start the test is skipped, saying why, and under
CI=true it fails (conftest.py): it never passes without running."""

import importlib.machinery
import importlib.util
import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

from test_bench import SWEEP

REPO = Path(__file__).resolve().parents[2]


def local_slurm():
    path = str(REPO / "scripts" / "local-slurm")
    loader = importlib.machinery.SourceFileLoader("local_slurm", path)
    module = importlib.util.module_from_spec(importlib.util.spec_from_loader("local_slurm", loader))
    loader.exec_module(module)
    return module


@pytest.fixture
def slurm_cluster():
    if os.environ.get("SLURM_CONF"):
        r = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True)
        if r.returncode != 0 or r.stdout.strip() != "idle":
            pytest.skip(f"the cluster of SLURM_CONF={os.environ['SLURM_CONF']} is not idle: "
                        f"{r.stdout.strip()} {r.stderr.strip()}")
        yield dict(os.environ)
        return
    slurm = local_slurm()
    # Not under pytest's tmp_path: its folders are private to root, and
    # munged runs as the munge user, which must reach its socket and log.
    root = Path(tempfile.mkdtemp(prefix="raybench-slurm-"))
    try:
        conf = slurm.start(root)
    except slurm.ClusterError as e:
        slurm.stop(root)
        pytest.skip(f"Slurm cannot start: {e}")
    try:
        yield dict(os.environ, SLURM_CONF=str(conf))
    finally:
        slurm.stop(root)


def test_slurm_job_array_and_merge_equal_an_unsharded_run(slurm_cluster, cli, tmp_path):
    env = slurm_cluster
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(SWEEP)
    out = tmp_path / "out"
    env = dict(env, RAYBENCH_CACHE=str(tmp_path / "cache"))
    r = subprocess.run(["bash", "scripts/sweep", str(sweep), str(out), "--slurm", "2"], cwd=REPO, env=env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "submitted array job" in r.stdout
    deadline = time.time() + 240
    while time.time() < deadline:
        queue = subprocess.run(["squeue", "-h"], env=env, capture_output=True, text=True).stdout.strip()
        if not queue:
            break
        time.sleep(1)
    logs = "".join(p.read_text() for p in sorted(out.glob("slurm-*.out")))
    assert not queue, f"jobs still queued after 240 s:\n{queue}\n{logs}"
    merged_path = out / "results.json"
    assert merged_path.is_file(), f"the merge job wrote nothing:\n{logs}"
    assert {p.name for p in out.glob("shard-*.json")} == {"shard-1.json", "shard-2.json"}
    merged = json.loads(merged_path.read_text())

    single = tmp_path / "single.json"
    cli("bench", "--config", sweep, "--out", single, "--cache", tmp_path / "cache")
    whole = json.loads(single.read_text())
    key = lambda res: sorted((b["name"], b["run_type"], b.get("aggregate_name", "")) for b in res["benchmarks"])
    assert key(merged) == key(whole)
