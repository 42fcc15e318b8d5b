"""Shards on a real cluster engine: a single-node Slurm cluster (munge,
slurmctld, slurmd from Debian) started for the test, a two-task job array of
a small sweep plus the merge job, through scripts/sweep --slurm. The merged
file must hold exactly the benchmarks of an unsharded run. Where Slurm cannot
start, the test says why and is skipped; it never passes without running."""

import json
import os
import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

from test_bench import SWEEP

REPO = Path(__file__).resolve().parents[2]
DAEMONS = ["munged", "slurmctld", "slurmd", "sbatch", "squeue", "scontrol", "sinfo"]


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def find(program):
    return shutil.which(program) or shutil.which(program, path="/usr/sbin:/sbin")


@pytest.fixture
def slurm_cluster(tmp_path):
    missing = [d for d in DAEMONS if not find(d)]
    if missing:
        pytest.skip(f"Slurm cannot start: {', '.join(missing)} not installed (scripts/setup installs slurmctld, "
                    "slurmd, slurm-client and munge)")
    if os.geteuid() != 0:
        pytest.skip("Slurm cannot start: the single-node cluster needs root (slurmd runs jobs as their user)")
    # Not under tmp_path: pytest's folders are private to root, and munged
    # runs as the munge user, which must reach its socket and log.
    root = Path(tempfile.mkdtemp(prefix="raybench-slurm-"))
    root.chmod(0o755)
    munge = root / "munge"
    for d in (root / "state", root / "spool", munge):
        d.mkdir(parents=True)
    shutil.chown(munge, "munge", "munge")
    key = munge / "munge.key"
    if Path("/etc/munge/munge.key").is_file():
        shutil.copy("/etc/munge/munge.key", key)
    else:
        key.write_bytes(os.urandom(128))
    shutil.chown(key, "munge", "munge")
    key.chmod(0o600)
    sock = munge / "munge.socket"
    host = socket.gethostname()
    conf = root / "slurm.conf"
    conf.write_text(f"""ClusterName=raybench-test
SlurmctldHost={host}
SlurmUser=root
SlurmdUser=root
SlurmctldPort={free_port()}
SlurmdPort={free_port()}
AuthType=auth/munge
AuthInfo=socket={sock}
CredType=cred/munge
StateSaveLocation={root}/state
SlurmdSpoolDir={root}/spool
SlurmctldPidFile={root}/slurmctld.pid
SlurmdPidFile={root}/slurmd.pid
SlurmctldLogFile={root}/slurmctld.log
SlurmdLogFile={root}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName={host} CPUs=2 State=UNKNOWN
PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP
""")
    env = dict(os.environ, SLURM_CONF=str(conf))
    started = []

    def start(args, what):
        r = subprocess.run(args, env=env, capture_output=True, text=True, timeout=30)
        if r.returncode != 0:
            logs = "".join(p.read_text()[-2000:] for p in root.glob("*.log"))
            pytest.skip(f"Slurm cannot start: {what} exited {r.returncode}: {r.stderr.strip()} {logs}")
        started.append(what)

    try:
        # munge first: slurmctld and slurmd authenticate through it.
        start(["runuser", "-u", "munge", "--", find("munged"), f"--socket={sock}", f"--key-file={key}",
               f"--pid-file={munge}/munged.pid", f"--log-file={munge}/munged.log", f"--seed-file={munge}/seed"],
              "munged")
        start([find("slurmctld"), "-f", str(conf)], "slurmctld")
        start([find("slurmd"), "-f", str(conf)], "slurmd")
        deadline = time.time() + 60
        while time.time() < deadline:
            r = subprocess.run(["sinfo", "-h", "-o", "%T"], env=env, capture_output=True, text=True)
            if r.stdout.strip() == "idle":
                break
            time.sleep(0.5)
        else:
            pytest.skip(f"Slurm cannot start: the node never became idle ({r.stdout.strip()} {r.stderr.strip()})")
        yield env
    finally:
        if "slurmctld" in started:
            subprocess.run(["scontrol", "shutdown"], env=env, capture_output=True, timeout=30)
        for pidfile in (root / "slurmd.pid", root / "slurmctld.pid", munge / "munged.pid"):
            if pidfile.is_file():
                try:
                    os.kill(int(pidfile.read_text().split()[0]), 15)
                except (ProcessLookupError, ValueError):
                    pass
        shutil.rmtree(root, ignore_errors=True)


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
