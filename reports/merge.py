"""`python3 -m reports merge`: joins the result files of a sweep's shards
into one result file, still Google Benchmark's JSON (its tools/compare.py
reads it), written atomically. Refuses files from different machines or
sweep files, a benchmark in two files, a shard in two files and, unless
asked for a partial merge, a missing shard (DESIGN.md)."""

from __future__ import annotations

import json
import math
import re

from .model import BLOCK, ResultsError, check_disjoint, entry_name, read_result_file, results_from, write_atomically


def _context_text(data, key) -> str:
    value = data["context"].get(key)
    return value if isinstance(value, str) else ""


# The `shard` context of a file holding shards of a sweep: raybench's `i/N`,
# or a partial merge's (what _merged_shard writes for one).
SHARD = re.compile(r"(\d+)/(\d+)")
PARTIAL = re.compile(r"partial merge: shards (\d+(?:,\d+)*) of (\d+) ")


def _shards(data) -> tuple[list[int], int] | None:
    """The shards a file holds and the sweep's shard count; None for a file
    of no sharded sweep (`1/1`, no `shard`, a complete merge)."""
    text = _context_text(data, "shard")
    if m := SHARD.fullmatch(text):
        held, count = [int(m[1])], int(m[2])
    elif m := PARTIAL.match(text):
        held, count = [int(i) for i in m[1].split(",")], int(m[2])
    else:
        return None
    return (held, count) if count > 1 else None


def _check_shards(paths, files) -> tuple[list[int], int] | None:
    """The shards the files hold together, sorted, and the sweep's shard
    count (None: no file holds shards); refuses a shard in two files and
    shards of different counts."""
    holder: dict[int, str] = {}  # shard: the file holding it
    count = first = None
    for path, data in zip(paths, files):
        if (shards := _shards(data)) is None:
            continue
        held, n = shards
        if count is None:
            count, first = n, f"{path} is shard {held[0]}/{n}"
        elif n != count:
            raise ResultsError(f"{path}: shard {held[0]}/{n}, but {first}: shards of different counts are not "
                               "one sweep")
        for i in held:
            if i in holder:
                raise ResultsError(f"{path}: shard {i}/{n} is already in an earlier file ({holder[i]})")
            holder[i] = path
    return (sorted(holder), count) if count else None


def _merged_shard(paths, files, partial) -> str:
    """The merged file's `shard`: `merged from N files`, or for a partial
    merge the shards it holds and those it lacks (which a later merge reads
    back: PARTIAL). Without `partial`, a missing shard is refused."""
    held, count = _check_shards(paths, files) or ([], 0)  # no sharded file: no shard missing
    missing = [f"{i}/{count}" for i in range(1, count + 1) if i not in held]
    if not missing:
        return f"merged from {len(paths)} files"
    if not partial:
        raise ResultsError(f"shard{'s' if len(missing) > 1 else ''} {', '.join(missing)} missing: merge every shard "
                           "of the sweep, or pass --allow-partial to merge only these")
    return f"partial merge: shards {','.join(map(str, held))} of {count} ({', '.join(missing)} missing)"


def _merged_block(paths, files):
    """The `raybench` blocks as one: the same families, every accelerator
    and scene of every file (the same entry where two files have one)."""
    blocks = [(path, data.get(BLOCK)) for path, data in zip(paths, files)]
    if all(b is None for _, b in blocks):
        return None
    first_path, first = blocks[0]
    for path, b in blocks:
        if (b is None) != (first is None):
            with_block = path if b is not None else first_path
            raise ResultsError(f"{path}: written by another raybench than {first_path} (only {with_block} has a "
                               f"'{BLOCK}' block)")
        if b.get("families") != first.get("families"):
            raise ResultsError(f"{path}: {BLOCK}.families differ from {first_path}'s (another raybench build)")
    merged = dict(first)
    for key in ("accelerators", "scenes"):
        joined = {}
        for path, b in blocks:
            for name, entry in b.get(key, {}).items():
                if name in joined and joined[name] != entry:
                    raise ResultsError(f"{path}: {BLOCK}.{key}['{name}'] differs from an earlier file's")
                joined[name] = entry
        merged[key] = joined
    return merged


def merge(paths, partial=False) -> dict:
    """The first file's context (`shard`: `merged from N files`, or which
    shards a partial merge holds), every file's benchmarks in order, and
    their `raybench` blocks joined."""
    if not paths:
        raise ResultsError("no input files")
    files = [read_result_file(p) for p in paths]
    for path, data in zip(paths, files):
        results_from(data, path, warn=lambda m: None)  # what the other commands will read of it
    machine, sweep = _context_text(files[0], "machine_fingerprint"), _context_text(files[0], "sweep_sha256")
    for path, data in zip(paths[1:], files[1:]):
        if _context_text(data, "machine_fingerprint") != machine:
            raise ResultsError(f"{path}: measured on another machine than {paths[0]} (fingerprint "
                               f"{_context_text(data, 'machine_fingerprint')} vs {machine}); results from different "
                               "machines are not comparable")
        if _context_text(data, "sweep_sha256") != sweep:
            raise ResultsError(f"{path}: from another sweep file than {paths[0]}")
    shard = _merged_shard(paths, files, partial)
    check_disjoint((path, map(entry_name, data["benchmarks"])) for path, data in zip(paths, files))
    merged = dict(files[0])
    merged["context"] = {**files[0]["context"], "shard": shard}
    merged["benchmarks"] = [e for data in files for e in data["benchmarks"]]
    block = _merged_block(paths, files)
    if block is not None:
        merged[BLOCK] = block
    return merged


def _strict(value):
    """NaN and infinities as null, as raybench writes them: strict JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _strict(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_strict(v) for v in value]
    return value


def merge_files(paths, out, partial=False):
    write_atomically(out, json.dumps(_strict(merge(paths, partial)), indent=2) + "\n")
