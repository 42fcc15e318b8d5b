"""Bad input of any kind: exit code 1, one clear message on stderr naming
what was wrong, and no output file created or touched (DESIGN.md)."""

import os
import re
import socket
import subprocess

import pytest

TRIANGLES_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n"
RAYS_CSV = "ox,oy,oz,dx,dy,dz\n0.2,0.2,1,0,0,-1\n0.7,0.7,1,0,0,-1\n"

# name -> (files to create, command after `raybench`, what stderr must name).
# {dir} is the folder of the inputs; every command writes {out} (and trace
# also {stats}), which must not appear.
CASES = {
    "trace-bad-flag": ({}, "trace --mesh {dir}/ok.obj --rays {dir}/ok.csv --accel brute --out {out} --bogus", "--bogus"),
    "trace-bad-spec-value": ({}, "trace --mesh {dir}/ok.obj --rays {dir}/ok.csv --accel brute:kernel=foo --out {out}", ("kernel", "foo")),
    "trace-bad-spec-value-bvh": ({}, "trace --mesh {dir}/ok.obj --rays {dir}/ok.csv --accel bvh:split=foo --out {out}", ("split", "foo")),
    "trace-unknown-accel": ({}, "trace --mesh {dir}/ok.obj --rays {dir}/ok.csv --accel nosuch --out {out}", "nosuch"),
    "trace-bad-query": ({}, "trace --mesh {dir}/ok.obj --rays {dir}/ok.csv --accel brute --query sideways --out {out}", "sideways"),
    "trace-missing-mesh": ({}, "trace --mesh {dir}/absent.obj --rays {dir}/ok.csv --accel brute --out {out}", "absent.obj"),
    "trace-missing-rays": ({}, "trace --mesh {dir}/ok.obj --rays {dir}/absent.csv --accel brute --out {out}", "absent.csv"),
    "rays-bad-number": (
        {"bad.csv": "ox,oy,oz,dx,dy,dz\n0,0,1,0,0,-1\n0,0,1,0,abc,-1\n"},
        "trace --mesh {dir}/ok.obj --rays {dir}/bad.csv --accel brute --out {out}", "bad.csv"),
    "rays-short-row": (
        {"bad.csv": "ox,oy,oz,dx,dy,dz\n0,0,1,0,0\n"},
        "trace --mesh {dir}/ok.obj --rays {dir}/bad.csv --accel brute --out {out}", "bad.csv"),
    "rays-bad-header": (
        {"bad.csv": "x,y,z,dx,dy,dz\n0,0,1,0,0,-1\n"},
        "trace --mesh {dir}/ok.obj --rays {dir}/bad.csv --accel brute --out {out}", "bad.csv"),
    "mesh-index-out-of-range": (
        {"bad.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"},
        "trace --mesh {dir}/bad.obj --rays {dir}/ok.csv --accel brute --out {out}", "bad.obj"),
    "mesh-non-finite-vertex": (
        {"bad.obj": "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"},
        "trace --mesh {dir}/bad.obj --rays {dir}/ok.csv --accel brute --out {out}", "bad.obj"),
    "mesh-truncated-off": (
        {"bad.off": "OFF\n4 2 0\n0 0 0\n1 0 0\n"},
        "trace --mesh {dir}/bad.off --rays {dir}/ok.csv --accel brute --out {out}", "bad.off"),
    "mesh-unknown-format": (
        {"bad.xyz": "0 0 0\n"}, "trace --mesh {dir}/bad.xyz --rays {dir}/ok.csv --accel brute --out {out}", "bad.xyz"),
    "gen-unknown-generator": ({}, "gen nosuch --tris 100 --out {out}", "nosuch"),
    "gen-unknown-key": ({}, "gen sphere --tris 100 --set nokey=1 --out {out}", "nokey"),
    "gen-bad-value": ({}, "gen sphere --tris 100 --set bumps=abc --out {out}", "bumps"),
    "gen-bad-flag": ({}, "gen sphere --bogus --out {out}", "--bogus"),
    "rays-unknown-kind": ({}, "rays nosuch --mesh {dir}/ok.obj --count 10 --out {out}", "nosuch"),
    "rays-missing-mesh": ({}, "rays random --mesh {dir}/absent.obj --count 10 --out {out}", "absent.obj"),
    # Refused at once, not after memory runs out.
    "rays-too-many": ({}, "rays random --mesh {dir}/ok.obj --count 500000000 --out {out}",
                      ("--count 500000000", "more than 100000000")),
    # CLI11 would read -5 as 2^64 - 5.
    "gen-negative-tris": ({}, "gen sphere --tris -5 --out {out}", ("--tris", "-5 is negative")),
    "rays-negative-count": ({}, "rays random --mesh {dir}/ok.obj --count -5 --out {out}", ("--count", "-5 is negative")),
}


def output_names(case):
    """The files a command would write: trace writes hits (and stats), gen a mesh, rays a ray file."""
    command = CASES[case][1].split()[0]
    return {"trace": ["hits.csv", "stats.json"], "gen": ["mesh.obj"], "rays": ["rays.csv"]}[command]


def run_case(cli, case, inputs, outputs):
    files, command, _ = CASES[case]
    (inputs / "ok.obj").write_text(TRIANGLES_OBJ)
    (inputs / "ok.csv").write_text(RAYS_CSV)
    for name, text in files.items():
        (inputs / name).write_text(text)
    names = output_names(case)
    args = command.format(dir=inputs, out=outputs / names[0]).split()
    if len(names) > 1:
        args += ["--stats", str(outputs / names[1])]
    return cli(*args, ok=False)


def check_message(case, result):
    expected = CASES[case][2]
    expected = (expected,) if isinstance(expected, str) else expected
    assert result.returncode == 1, f"exit {result.returncode}, stderr: {result.stderr}"
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    for text in expected:
        assert text in lines[0], f"stderr does not name {text!r}: {result.stderr}"


@pytest.mark.parametrize("case", CASES)
def test_bad_input_fails_cleanly_without_output(cli, case, tmp_path):
    inputs, outputs = tmp_path / "in", tmp_path / "out"
    inputs.mkdir()
    outputs.mkdir()
    result = run_case(cli, case, inputs, outputs)
    check_message(case, result)
    assert list(outputs.iterdir()) == [], "an output (or temporary) file was left behind"


@pytest.mark.parametrize("case", CASES)
def test_bad_input_leaves_existing_output_untouched(cli, case, tmp_path):
    inputs, outputs = tmp_path / "in", tmp_path / "out"
    inputs.mkdir()
    outputs.mkdir()
    for name in output_names(case):
        (outputs / name).write_text("earlier result\n")
    result = run_case(cli, case, inputs, outputs)
    check_message(case, result)
    assert sorted(p.name for p in outputs.iterdir()) == sorted(output_names(case))
    for name in output_names(case):
        assert (outputs / name).read_text() == "earlier result\n", f"{name} was modified"


def test_output_to_a_fifo_is_written_in_place(cli, tmp_path):
    """A special file (here a FIFO, like /dev/null) is written, not replaced by
    a renamed temporary file."""
    import os
    import stat
    import threading

    mesh, rays, fifo = tmp_path / "m.ply", tmp_path / "r.csv", tmp_path / "hits.fifo"
    cli("gen", "sphere", "--tris", "200", "--out", mesh)
    cli("rays", "random", "--mesh", mesh, "--count", "10", "--out", rays)
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(open(fifo).read()))
    reader.start()
    cli("trace", "--mesh", mesh, "--rays", rays, "--accel", "brute", "--out", fifo)
    reader.join(timeout=30)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert received and received[0].startswith("ray,hit,t,prim,u,v\n") and received[0].count("\n") == 11
    assert [p.name for p in tmp_path.iterdir() if ".tmp" in p.name] == []


@pytest.mark.parametrize("args, named", [(["bvh", "12x"], "TRIS '12x'"), (["bvh", "100", "0"], "RAYS '0'"),
                                         (["bvh:split=nope", "100", "100"], "'nope'"),
                                         (["bvh", "1", "1", "1", "1"], "5 arguments")])
def test_the_overhead_tool_names_a_bad_argument(raybench_bin, args, named):
    overhead = raybench_bin.parent / "raybench_overhead"
    r = subprocess.run([overhead, *args], capture_output=True, text=True)
    assert r.returncode == 1 and named in r.stderr and "usage: raybench_overhead" in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1, r.stderr
    r = subprocess.run([overhead, "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.startswith("usage: raybench_overhead")


@pytest.mark.parametrize("bad", ["out", "stats"])
def test_trace_checks_its_outputs_before_reading_or_tracing(cli, tmp_path, bad):
    # The mesh is missing too: an output that cannot be written must be
    # named first, before any input is read or anything traced.
    outputs = {"out": tmp_path / "hits.csv", "stats": tmp_path / "stats.json"}
    outputs[bad] = tmp_path / "absent" / outputs[bad].name
    (tmp_path / "ok.csv").write_text(RAYS_CSV)
    r = cli("trace", "--mesh", tmp_path / "absent.obj", "--rays", tmp_path / "ok.csv", "--accel", "brute",
            "--out", outputs["out"], "--stats", outputs["stats"], ok=False)
    assert r.returncode == 1 and f"{outputs[bad]}: cannot write (No such file or directory)" in r.stderr, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ok.csv"]


def test_a_killed_writers_temporary_file_is_removed_by_the_next_writer(cli, tmp_path):
    """SIGKILL leaves a temporary file beside the target; the next writer into
    that folder removes it once its process is gone, on this host only."""
    host = re.sub(r"[^A-Za-z0-9-]", "_", socket.gethostname()[:32]) or "localhost"
    gone = subprocess.Popen(["true"])
    gone.wait()
    inputs, outputs = tmp_path / "in", tmp_path / "out"
    inputs.mkdir()
    outputs.mkdir()
    (inputs / "ok.obj").write_text(TRIANGLES_OBJ)
    (inputs / "ok.csv").write_text(RAYS_CSV)
    stale = outputs / f"hits.csv.tmp.{host}.{gone.pid}.12345"
    kept = [outputs / f"hits.csv.tmp.{host}.{os.getpid()}.12345",  # its writer is alive
            outputs / f"hits.csv.tmp.other-host.{gone.pid}.12345",  # another host's process: unknown here
            outputs / f"notes.tmp.{host}"]  # not a temporary file's name
    for path in (stale, *kept):
        path.write_text("half a file")
    cli("trace", "--mesh", inputs / "ok.obj", "--rays", inputs / "ok.csv", "--accel", "brute",
        "--out", outputs / "hits.csv")
    assert sorted(p.name for p in outputs.iterdir()) == sorted(["hits.csv", *(p.name for p in kept)])
