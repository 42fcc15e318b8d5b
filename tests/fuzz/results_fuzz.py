"""Fuzzes the Python readers of result files (DESIGN.md, "Fuzzing") with
hypothesis: `reports.model.load_results` and `reports.history.add` on a
valid result file with parts replaced by arbitrary JSON, and on arbitrary
bytes. A reader may accept the file or refuse it with its own error
(ResultsError, HistoryError: one line, naming the file); any other exception
is a finding, and so is a refused `add` that leaves a database behind.
Every file in tests/fuzz/regressions/results/ is replayed first.

    python3 tests/fuzz/results_fuzz.py [SECONDS]   # default 60; 0: replay only
"""

import copy
import json
import sys
import tempfile
import time
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from reports.history import HistoryError, add  # noqa: E402
from reports.model import ResultsError, load_results  # noqa: E402

NAME = "sphere/1000/random/bvh:split=sah-binned/closest/1"
COUNTERS = {"rays": 1000.0, "triangles": 998.0, "build_seconds": 0.001, "memory_bytes": 4096.0, "misses": 0.0,
            "false_hits": 0.0, "wrong_prim": 0.0, "rays_per_second": 1e6, "nodes_per_ray": 12.0}
# A result file as `raybench bench` writes it, small: two repetitions and
# their median, the `raybench` block, the context keys the history stores.
TEMPLATE = {
    "context": {"date": "2026-12-01T02:00:00+00:00", "machine_fingerprint": "00112233aabbccdd", "num_cpus": 2,
                "cpu_model": "cpu", "memory_total": "24 GiB", "os": "Linux", "git_commit": "abc",
                "sweep_sha256": "0" * 64, "needs:sphere": "query=closest,max_error=0.0001,rays=1e+08"},
    "raybench": {"families": ["brute", "bvh"],
                 "accelerators": {"bvh:split=sah-binned": {"family": "bvh", "canonical": "bvh:split=sah-binned",
                                                           "in_house": True, "watertight": False, "kernel": "mt",
                                                           "robust": True}},
                 "scenes": {"sphere": {"needs": {"query": "closest", "max_error": 1e-4, "rays": 1e8},
                                       "mesh_sha256": None}}},
    "benchmarks": [
        *({"name": NAME, "run_name": NAME, "run_type": "iteration", "repetition_index": r, "repetitions": 2,
           "threads": 1.0, "iterations": 1, "real_time": 1.0 + r, "cpu_time": 1.0, "time_unit": "ms",
           "label": "bvh:split=sah-binned", **COUNTERS} for r in range(2)),
        {"name": NAME + "_median", "run_name": NAME, "run_type": "aggregate", "aggregate_name": "median",
         "real_time": 1.5, "time_unit": "ms", "label": "bvh:split=sah-binned", **COUNTERS},
    ],
}

json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=12),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=8), inner, max_size=3),
    max_leaves=8)


def paths(value, here=()):
    """Every place in the document: dict keys and list indices, as tuples."""
    yield here
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list) else ()
    for key, child in items:
        yield from paths(child, (*here, key))


PLACES = list(paths(TEMPLATE))[1:]


@st.composite
def mutated_documents(draw):
    """The template with a few places replaced by arbitrary JSON or removed."""
    doc = copy.deepcopy(TEMPLATE)
    for _ in range(draw(st.integers(1, 4))):
        place = draw(st.sampled_from(PLACES))
        parent = doc
        try:
            for key in place[:-1]:
                parent = parent[key]
            if draw(st.booleans()) and isinstance(parent, dict):
                parent.pop(place[-1], None)
            else:
                parent[place[-1]] = draw(json_values)
        except (KeyError, IndexError, TypeError):  # an earlier change removed or replaced the place
            pass
    return json.dumps(doc, allow_nan=True).encode()


def check(data: bytes):
    """Reads `data` as a result file with both readers; raises on a finding."""
    with tempfile.TemporaryDirectory() as folder:
        results, db = Path(folder) / "results.json", Path(folder) / "history.sqlite"
        results.write_bytes(data)
        try:
            load_results(results, warn=lambda message: None)
        except ResultsError as e:
            assert "\n" not in str(e), f"a multi-line error: {e!r}"
        try:
            add(results, db)
        except (ResultsError, HistoryError) as e:
            assert "\n" not in str(e), f"a multi-line error: {e!r}"
            leftovers = sorted(p.name for p in Path(folder).iterdir() if p != results)
            assert not leftovers, f"a refused add left {leftovers}"


documents = mutated_documents() | st.binary(max_size=256) | json_values.map(lambda v: json.dumps(v).encode())


def fuzz(seconds: float) -> int:
    """Runs hypothesis in batches until `seconds` have passed; the examples run."""
    examples, deadline = 0, time.monotonic() + seconds
    batch = 200

    @settings(max_examples=batch, deadline=None, database=None, derandomize=False,
              suppress_health_check=list(HealthCheck))
    @given(documents)
    def property_(data):
        check(data)

    while time.monotonic() < deadline:
        property_()
        examples += batch
    return examples


def main(argv):
    seconds = float(argv[0]) if argv else 60.0
    regressions = sorted((ROOT / "tests" / "fuzz" / "regressions" / "results").glob("*"))
    for path in regressions:
        check(path.read_bytes())
    print(f"results: {len(regressions)} regression inputs replayed, {fuzz(seconds)} examples fuzzed")


if __name__ == "__main__":
    main(sys.argv[1:])
