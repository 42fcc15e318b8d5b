"""Expected failures of the python3 -m reports commands (an output that
cannot be written, an input that is missing): one line with the command's
prefix, no traceback, and nothing created (DESIGN.md)."""

import errno
import os
from pathlib import Path

import pytest

from test_reports import make_results, reports_cli, write

# name -> (the command after `python3 -m reports`, exit code, what its line names);
# {r}: a result file, {file}: a plain file (so {file}/x is no folder), {dir}: an empty folder.
CASES = {
    "build-out-under-a-file": ("build {r} --out {file}/report", 2, "{file}/report: cannot write the report there"),
    "build-csv-under-a-file": ("build {r} --out {dir}/report --csv {file}/csv", 2, "{file}/csv: cannot make"),
    "build-missing-history": ("build {r} --out {dir}/report --history {dir}/h.sqlite", 2,
                              "{dir}/h.sqlite: no such history database"),
    "merge-out-in-missing-folder": ("merge {r} --out {dir}/absent/m.json", 1, "{dir}/absent/m.json: cannot write"),
    "suspects-in-missing-folder": ("history check {r} --db {dir}/h.sqlite --suspects {dir}/absent/s.json", 2,
                                   "{dir}/absent/s.json: cannot write"),
    "trial-without-raybench": ("trial --raybench {dir}/raybench --runs 1", 2, "{dir}/raybench: no raybench program"),
}


def run(case, tmp_path):
    command, _, _ = CASES[case]
    folder = tmp_path / "empty"
    folder.mkdir()
    names = {"r": write(tmp_path / "r.json", make_results(reps=2, threads=(1,), tris=[1000])),
             "file": write(tmp_path / "plain.txt", "not a folder"), "dir": folder}
    return reports_cli(*command.format(**names).split(), ok=False), names


def one_line(r, command, code, named):
    assert r.returncode == code, r.stderr
    assert r.stderr.splitlines() == [r.stderr.strip()] and "Traceback" not in r.stderr, r.stderr
    assert r.stderr.startswith(f"reports {command.split()[0]}: ") and named in r.stderr, r.stderr


@pytest.mark.parametrize("case", CASES)
def test_an_expected_failure_is_one_line(tmp_path, case):
    r, names = run(case, tmp_path)
    command, code, named = CASES[case]
    one_line(r, command, code, named.format(**names))
    assert list(names["dir"].iterdir()) == []  # no report, database or temporary file


def test_a_read_only_folder_is_named_not_hidden_by_the_cleanup(tmp_path, monkeypatch):
    """In a read-only folder the temporary file is never made, and removing
    it fails too (EROFS, not ENOENT): the error is the write's."""
    def read_only(*args, **kwargs):
        raise OSError(errno.EROFS, os.strerror(errno.EROFS))

    r = write(tmp_path / "r.json", make_results(reps=2, threads=(1,), tris=[1000]))
    real_open = open
    monkeypatch.setattr("builtins.open", lambda path, *a, **k: read_only() if ".tmp" in str(path) else
                        real_open(path, *a, **k))
    monkeypatch.setattr(Path, "unlink", read_only)
    one_line(reports_cli("merge", r, "--out", tmp_path / "m.json", ok=False), "merge", 1,
             f"{tmp_path / 'm.json'}: cannot write (Read-only file system)")
