"""reports merge and a sweep's shards: every shard merges in any order, a
missing shard or one given twice is refused with one line and no output, a
partial merge needs --allow-partial and says so in its context (and a later merge
with the missing shards completes it), and files without shards merge as
they always did."""

import json
from pathlib import Path

from test_reports import make_results, reports_cli, write


def merge(*args):
    return reports_cli("merge", *args, ok=False)


def read(path):
    return json.loads(Path(path).read_text())


def names(data):
    return sorted(e["name"] for e in data["benchmarks"])


def sweep():
    return make_results(reps=2, specs=["bvh:split=sah-binned", "kdtree:split=sah", "embree:quality=medium"],
                        tris=[1000, 10000], threads=(1,))


def shards(tmp_path, count):
    """The result files of `sweep()` run as `raybench bench --shard i/count`:
    benchmark k in shard (k mod count) + 1, the context saying `i/count`."""
    data = sweep()
    order = list(dict.fromkeys(e["run_name"] for e in data["benchmarks"]))
    paths = []
    for i in range(1, count + 1):
        part = json.loads(json.dumps(data))
        part["context"]["shard"] = f"{i}/{count}"
        part["benchmarks"] = [e for e in part["benchmarks"] if order.index(e["run_name"]) % count == i - 1]
        paths.append(write(tmp_path / f"shard-{i}.json", part))
    return paths


def refused(r, message):
    """A refusal: exit 1, exactly this one line."""
    assert r.returncode == 1, r.stdout
    assert r.stderr.splitlines() == [f"reports merge: {message}"], r.stderr


def test_every_shard_merges_in_any_order(tmp_path):
    one, two, three = shards(tmp_path, 3)
    out = tmp_path / "all.json"
    assert merge(three, one, two, "--out", out).returncode == 0
    merged = read(out)
    assert names(merged) == names(sweep())
    assert merged["context"]["shard"] == "merged from 3 files"


def test_a_missing_shard_is_refused_and_nothing_written(tmp_path):
    one, _ = shards(tmp_path, 2)
    out = tmp_path / "all.json"
    refused(merge(one, "--out", out),
            "shard 2/2 missing: merge every shard of the sweep, or pass --allow-partial to merge only these")
    assert not out.exists()
    one, _, three, _ = shards(tmp_path, 4)
    out.write_text("the previous merge")
    refused(merge(one, three, "--out", out),
            "shards 2/4, 4/4 missing: merge every shard of the sweep, or pass --allow-partial to merge only these")
    assert out.read_text() == "the previous merge"
    assert sorted(p.name for p in tmp_path.iterdir() if ".tmp" in p.name) == []


def test_a_shard_given_twice_is_refused_even_with_partial(tmp_path):
    one, two = shards(tmp_path, 2)
    again = write(tmp_path / "shard-1-again.json", read(one))
    out = tmp_path / "all.json"
    for partial in ([], ["--allow-partial"]):
        refused(merge(one, two, again, "--out", out, *partial),
                f"{again}: shard 1/2 is already in an earlier file ({one})")
        assert not out.exists()


def test_shards_of_different_counts_are_refused(tmp_path):
    (tmp_path / "two").mkdir()
    (tmp_path / "three").mkdir()
    one, _ = shards(tmp_path / "two", 2)
    _, _, three = shards(tmp_path / "three", 3)
    out = tmp_path / "all.json"
    for partial in ([], ["--allow-partial"]):
        refused(merge(one, three, "--out", out, *partial),
                f"{three}: shard 3/3, but {one} is shard 1/2: shards of different counts are not one sweep")
        assert not out.exists()


def test_a_partial_merge_says_so_and_completes_later(tmp_path):
    one, two, three, four = shards(tmp_path, 4)
    partial = tmp_path / "partial.json"
    assert merge(three, one, "--allow-partial", "--out", partial).returncode == 0
    data = read(partial)
    assert data["context"]["shard"] == "partial merge: shards 1,3 of 4 (2/4, 4/4 missing)"
    assert names(data) == sorted(names(read(one)) + names(read(three)))
    # Still partial with one more; complete with the last, no --allow-partial needed.
    refused(merge(partial, two, "--out", tmp_path / "x.json"),
            "shard 4/4 missing: merge every shard of the sweep, or pass --allow-partial to merge only these")
    out = tmp_path / "all.json"
    assert merge(partial, four, two, "--out", out).returncode == 0
    merged = read(out)
    assert names(merged) == names(sweep()) and merged["context"]["shard"] == "merged from 3 files"
    # The partial file again with one of its shards is a shard given twice.
    refused(merge(partial, three, two, four, "--out", out),
            f"{three}: shard 3/4 is already in an earlier file ({partial})")


def test_partial_with_every_shard_is_a_full_merge(tmp_path):
    out = tmp_path / "all.json"
    assert merge(*shards(tmp_path, 2), "--allow-partial", "--out", out).returncode == 0
    assert read(out)["context"]["shard"] == "merged from 2 files"


def test_files_without_shards_merge_as_before(tmp_path):
    """No `shard` key (files of older raybench builds) or `1/1` (a run not
    sharded: say two --filter runs of one sweep)."""
    data = sweep()
    order = list(dict.fromkeys(e["run_name"] for e in data["benchmarks"]))
    first = set(order[:len(order) // 2])
    for shard in (None, "1/1"):
        parts = [json.loads(json.dumps(data)) for _ in range(2)]
        for part, in_first in zip(parts, (True, False)):
            part["benchmarks"] = [e for e in part["benchmarks"] if (e["run_name"] in first) == in_first]
            if shard:
                part["context"]["shard"] = shard
        a, b = write(tmp_path / "a.json", parts[0]), write(tmp_path / "b.json", parts[1])
        out = tmp_path / "all.json"
        assert merge(a, b, "--out", out).returncode == 0
        merged = read(out)
        assert names(merged) == names(data) and merged["context"]["shard"] == "merged from 2 files"
        # One such file alone is complete too.
        assert merge(a, "--out", out).returncode == 0
