"""Fixtures for driving the real `raybench` program (DESIGN.md's command-line
contract). The program is $RAYBENCH_BIN, else the repository's
build/bin/raybench; a missing program fails the suite, it never skips it."""

import os
import subprocess
import tarfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

# Real meshes nobody here generated: libcgal-demo's data archive.
CGAL_DATA = Path("/usr/share/doc/libcgal-dev/data.tar.gz")
CGAL_MESHES = {
    "pig": "data/meshes/pig.off",  # 891 triangles
    "elephant": "data/meshes/elephant.off",  # 5558 triangles
    "mpi": "data/meshes/mpi.off",  # polygons of 3 to 10 sides: fan triangulation
}


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Under CI=true nothing skips: a test that cannot run fails, saying why."""
    outcome = yield
    report = outcome.get_result()
    if os.environ.get("CI") == "true" and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = f"skipped under CI=true, which must run every test: {reason}"


@pytest.fixture(scope="session")
def raybench_bin():
    path = Path(os.environ.get("RAYBENCH_BIN", REPO / "build" / "bin" / "raybench"))
    if not (path.is_file() and os.access(path, os.X_OK)):
        pytest.fail(f"raybench program not found at {path}: run `bash scripts/setup` or set RAYBENCH_BIN", pytrace=False)
    return path


@pytest.fixture(scope="session")
def cli(raybench_bin):
    """cli(*args, ok=True): runs raybench; with ok, a non-zero exit fails the
    test showing stderr."""

    def run(*args, ok=True):
        result = subprocess.run([str(raybench_bin), *map(str, args)], capture_output=True, text=True, timeout=300)
        if ok and result.returncode != 0:
            pytest.fail(f"raybench {' '.join(map(str, args))} exited {result.returncode}:\n{result.stderr}", pytrace=False)
        return result

    return run


@pytest.fixture(scope="session")
def cgal_mesh_dir(tmp_path_factory):
    if not CGAL_DATA.is_file():
        pytest.fail(f"{CGAL_DATA} missing: the libcgal-demo package provides it (bash scripts/setup installs it)", pytrace=False)
    out = tmp_path_factory.mktemp("cgal")
    with tarfile.open(CGAL_DATA) as archive:
        for name, member in CGAL_MESHES.items():
            source = archive.extractfile(member)
            assert source is not None, f"{CGAL_DATA}: {member} missing"
            (out / f"{name}.off").write_bytes(source.read())
    return out
