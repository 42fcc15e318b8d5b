"""Comparing runs: per benchmark the change in the median of a metric (wall,
cpu or ratio; model.METRICS) and a two-sided Mann-Whitney U test over the
repetitions. A regression is slower by more than the threshold with
p < alpha (and, against a history, beyond every earlier run's median); an
improvement likewise faster. The counters that are not timings are checked
beside it: any increase of a wrong-answer counter is a regression (they are
deterministic for a given input), and build time and memory have thresholds
of their own."""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass
from typing import Mapping, Sequence

from scipy.stats import mannwhitneyu
from scipy.stats import t as student_t

from .model import AUTO, DETERMINISTIC, METRICS, WRONG_ANSWERS, Benchmark, finite_number, load_results, metric_samples, resolve_metric

METRIC_CHOICES = (AUTO, *METRICS)


@dataclass(frozen=True)
class Verdict:
    name: str
    metric: str  # the metric judged (auto resolved)
    base: float  # the earlier side's median
    new: float
    n_base: int
    n_new: int
    p: float  # nan when a side has no repetitions to test
    change: float  # new / base - 1: positive is slower
    verdict: str  # "regression", "improvement" or "same"


@dataclass(frozen=True)
class CounterChange:
    """A change of a counter that is not a timing (accuracy, build, memory)."""

    name: str
    counter: str
    base: float
    new: float
    verdict: str  # "regression" or "improvement"


@dataclass(frozen=True)
class Thresholds:
    # Relative change of the metric's median; asv's default factor is 1.1 too.
    # At 5% a run beside a busy process was flagged once (+5.9% on the
    # ratio, p = 1.6e-6) against a history of runs made minutes apart.
    speed: float = 0.10
    alpha: float = 0.05  # significance level of the MWU test
    build: float = 1.0  # relative change of build_seconds: a single build's wall time, noisy
    memory: float = 0.05  # relative change of memory_bytes
    prediction: float = 0.999  # against a history: a change must leave this prediction interval of its runs
    # Relative change of a deterministic count (model.DETERMINISTIC, and the
    # build's instructions): the same binary repeats it exactly, so any
    # change is the code's; below 1% it is not worth a person's look.
    instructions: float = 0.01
    history_runs: int = 3  # earlier runs a history needs before its spread, and so speed, can be judged


def smallest_p(n1: int, n2: int) -> float:
    """The smallest two-sided p the exact Mann-Whitney U test can give: both
    samples completely separated, 2 / C(n1 + n2, n1)."""
    return min(1.0, 2.0 / math.comb(n1 + n2, n1)) if n1 and n2 else 1.0


def judge(name, metric, base, new, t: Thresholds, base_medians=None) -> Verdict | None:
    """base, new: the metric's values over the repetitions. base_medians (a
    history): each earlier run's median; with fewer than `t.history_runs`
    of them there is no verdict (None). The earlier side's median is then
    the median of theirs, and a change counts only beyond all of them and outside the
    one-sided `t.prediction` interval for a next run's median that they
    predict (Student's t with n - 1 degrees of freedom: mean + t * s *
    sqrt(1 + 1/n)), which is wide while the history is short. Runs differ
    from one another by more than repetitions within a run do (the memory
    each run's structures landed in, the machine's neighbours), and a
    history's own spread is not a regression."""
    if base_medians is not None and len(base_medians) < t.history_runs:
        return None  # no spread to judge against yet
    medians = base_medians or [statistics.median(base)]
    base_median, new_median = statistics.median(medians), statistics.median(new)
    deterministic = metric in DETERMINISTIC  # repetitions repeat one count: nothing to test, only the size
    p = math.nan
    if not deterministic and len(base) and len(new):
        p = float(mannwhitneyu(base, new, alternative="two-sided").pvalue)
        if len(set(base) | set(new)) == 1:
            p = 1.0  # identical samples: scipy gives nan, there is no difference
    change = new_median / base_median - 1.0 if base_median > 0 else 0.0
    low, high = min(medians), max(medians)
    if len(medians) >= 2:
        n, mean = len(medians), statistics.mean(medians)
        half_width = student_t.ppf(t.prediction, n - 1) * statistics.stdev(medians) * math.sqrt(1 + 1 / n)
        low, high = min(low, mean - half_width), max(high, mean + half_width)
    significant, threshold = (True, t.instructions) if deterministic else (p < t.alpha, t.speed)
    verdict = ("regression" if significant and change > threshold and new_median > high else
               "improvement" if significant and change < -threshold and new_median < low else "same")
    return Verdict(name, metric, base_median, new_median, len(base), len(new), p, change, verdict)


def judge_benchmark(name, earlier: Sequence[list[Mapping]], new: list[Mapping], metric, t: Thresholds,
                    history=True):
    """A benchmark's speed verdict against earlier runs (their repetitions):
    a history (see judge), or with history=False one run compared
    repetition against repetition. None if a side lacks the metric or the
    history is too short."""
    metric = resolve_metric(new, metric)
    runs = [samples for reps in earlier if (samples := metric_samples(reps, metric))]
    new_samples = metric_samples(new, metric)
    if not runs or not new_samples:
        return None
    pooled = [x for samples in runs for x in samples]
    return judge(name, metric, pooled, new_samples, t, [statistics.median(r) for r in runs] if history else None)


def counter_changes(name, earlier: Sequence[Mapping], new: Mapping, t: Thresholds) -> list[CounterChange]:
    """earlier: the medians of each earlier run's counters, oldest first.
    Wrong answers are compared exactly with the latest run; the build (its
    instructions where counted, else its time) and memory with their
    thresholds beyond every earlier run."""
    out = []
    for key in WRONG_ANSWERS:
        before, now = finite_number(earlier[-1], key), finite_number(new, key)
        if before is not None and now is not None and now != before:
            out.append(CounterChange(name, key, before, now, "regression" if now > before else "improvement"))
    # A build whose instructions were counted is judged on them, not on its
    # wall time, which a busy machine moves by more than any threshold.
    counted = finite_number(new, "build_instructions_per_triangle") is not None
    build = ("build_instructions_per_triangle", t.instructions) if counted else ("build_seconds", t.build)
    for key, threshold in (build, ("memory_bytes", t.memory)):
        values = [v for c in earlier if (v := finite_number(c, key)) is not None]
        now = finite_number(new, key)
        if not values or now is None:
            continue
        if now > max(values) * (1 + threshold):
            out.append(CounterChange(name, key, statistics.median(values), now, "regression"))
        elif now < min(values) * (1 - threshold):
            out.append(CounterChange(name, key, statistics.median(values), now, "improvement"))
    return out


# The counter a failed benchmark's verdict names: Google Benchmark's field.
FAILED = "error_occurred"


def failures(failed: Mapping[str, str], measured_before) -> list[CounterChange]:
    """A benchmark that failed in the new run (model.Results.failed) is a
    regression, not a benchmark gone missing: error_occurred from 0 (the
    earlier side measured it) or nan (it has none) to 1."""
    return [CounterChange(name, FAILED, 0.0 if name in measured_before else math.nan, 1.0, "regression")
            for name in failed]


def failure_list(failed: Mapping[str, str], path) -> str:
    """The failed benchmarks of a run with their reasons, for the report text."""
    return "\n".join([f"{len(failed)} benchmark(s) failed in {path}:",
                      *(f"- {name}: {message}" for name, message in failed.items())])


def markdown_table(verdicts, base_title="base", new_title="new") -> str:
    lines = [f"| benchmark | metric | {base_title} median | {new_title} median | change | p (MWU) | n | verdict |",
             "|---|---|---:|---:|---:|---:|---:|---|"]
    for v in verdicts:
        mark = {"regression": "**REGRESSION**", "improvement": "improvement"}.get(v.verdict, "")
        p = "—" if math.isnan(v.p) else f"{v.p:.3g}"  # a deterministic count is not tested
        lines.append(f"| {v.name} | {v.metric} | {v.base:.4g} | {v.new:.4g} | {v.change:+.1%} | {p} | "
                     f"{v.n_base} vs {v.n_new} | {mark} |")
    return "\n".join(lines)


def counter_table(changes, base_title="base", new_title="new") -> str:
    lines = [f"| benchmark | counter | {base_title} | {new_title} | verdict |", "|---|---|---:|---:|---|"]
    for c in changes:
        mark = "**REGRESSION**" if c.verdict == "regression" else "improvement"
        lines.append(f"| {c.name} | {c.counter} | {c.base:.6g} | {c.new:.6g} | {mark} |")
    return "\n".join(lines)


def power_note(verdicts, alpha) -> str | None:
    """Says when too few repetitions make p < alpha unreachable."""
    weak = [v for v in verdicts if v.metric not in DETERMINISTIC and smallest_p(v.n_base, v.n_new) >= alpha]
    if not weak:
        return None
    worst = min(weak, key=lambda v: (v.n_base, v.n_new))
    return (f"Note: with {worst.n_base} vs {worst.n_new} repetitions the smallest p a two-sided Mann-Whitney U test "
            f"can give is {smallest_p(worst.n_base, worst.n_new):.3g}, not below alpha = {alpha}: "
            f"{len(weak)} benchmark(s) cannot be flagged at all. Run more repetitions (5 vs 5 reaches 0.0079).")


def load_note(benchmarks: Sequence[Benchmark]) -> str | None:
    """Says when other work ran beside the measurement: a load average half
    a thread or more above the benchmark's own tracing threads, or CPU time
    stolen by the hypervisor."""
    excess, steals = [], []
    for b in benchmarks:
        for r in b.repetitions:
            if (load := finite_number(r, "load_average")) is not None and load >= 0:
                excess.append(load - b.threads)
            if (steal := finite_number(r, "steal_fraction")) is not None:
                steals.append(steal)
    notes = []
    if excess and max(excess) >= 0.5:
        notes.append(f"a load average up to {max(excess):.2f} above the benchmarks' own threads")
    if steals and max(steals) >= 0.02:
        notes.append(f"up to {max(steals):.1%} of the CPU time stolen by the hypervisor")
    return f"Warning: the machine was busy during the run: {'; '.join(notes)}." if notes else None


def summary(verdicts, changes, t: Thresholds) -> str:
    regressions = sum(v.verdict == "regression" for v in verdicts) + sum(c.verdict == "regression" for c in changes)
    improvements = sum(v.verdict == "improvement" for v in verdicts) + sum(c.verdict == "improvement" for c in changes)
    return (f"{regressions} regression(s), {improvements} improvement(s) among {len(verdicts)} benchmarks "
            f"(speed threshold {t.speed:.0%} at alpha {t.alpha}; build {t.build:.0%}; memory {t.memory:.0%}; "
            f"instruction counts {t.instructions:.0%}; wrong answers exactly).")


def has_regression(verdicts, changes) -> bool:
    return any(v.verdict == "regression" for v in verdicts) or any(c.verdict == "regression" for c in changes)


class Refused(Exception):
    """Inputs that can be read but not compared (exit 2)."""


def compare_files(base_path, new_path, thresholds=Thresholds(), metric=AUTO, force=False, warn=print):
    """Returns (verdicts, counter changes, report text); raises ResultsError
    or Refused."""
    base, new = load_results(base_path, warn), load_results(new_path, warn)
    mb, mn = base.context.get("machine_fingerprint"), new.context.get("machine_fingerprint")
    if mb != mn and not force:
        raise Refused(f"{new_path}: measured on another machine than {base_path} (machine_fingerprint {mn} vs {mb}; "
                      f"CPUs '{new.context.get('cpu_model')}' vs '{base.context.get('cpu_model')}'); "
                      "timings from different machines are not comparable (--force compares them anyway)")
    new_by_name = {b.name: b for b in new.benchmarks}
    # A scene whose mesh file changed under the same name is another scene.
    other_mesh = {s for s, h in base.catalogue.mesh_files.items() if new.catalogue.mesh_files.get(s, h) != h}
    common = [b for b in base.benchmarks if b.name in new_by_name and b.base_scene not in other_mesh]
    if not common and not new.failed:
        raise Refused(f"{base_path} and {new_path} have no benchmark in common"
                      + (f" (scene(s) {', '.join(sorted(other_mesh))}: another mesh file)" if other_mesh else ""))
    verdicts, changes, unjudged = [], [], []
    for b in common:
        n = new_by_name[b.name]
        v = judge_benchmark(b.name, [b.repetitions], n.repetitions, metric, thresholds, history=False)
        (verdicts.append(v) if v else unjudged.append(b.name))
        changes += counter_changes(b.name, [b.counters], n.counters, thresholds)
    changes += failures(new.failed, {b.name for b in base.benchmarks})
    if not verdicts and not new.failed:
        raise Refused(f"no benchmark common to {base_path} and {new_path} has the metric '{metric}' on both sides")
    out = [markdown_table(verdicts)]
    if new.failed:
        out.append("\n" + failure_list(new.failed, new_path))
    if changes:
        out.append("\n" + counter_table(changes))
    if mb != mn:
        out.append(f"\nWarning: different machines ({mb} vs {mn}), compared because of --force.")
    for scene in sorted(other_mesh):
        out.append(f"\nWarning: scene '{scene}' is another mesh file in the two runs (SHA-256 "
                   f"{base.catalogue.mesh_files[scene][:12]} vs {new.catalogue.mesh_files[scene][:12]}): its "
                   "benchmarks were not compared.")
    only = sum(b.base_scene not in other_mesh for b in base.benchmarks) + \
        sum(b.base_scene not in other_mesh for b in new.benchmarks) - 2 * len(common) - \
        sum(b.name in new.failed for b in base.benchmarks)  # listed as failed above
    if only:
        out.append(f"\n{only} benchmark(s) are in only one of the files and were not compared.")
    if unjudged:
        out.append(f"\n{len(unjudged)} benchmark(s) lack the metric '{metric}' on one side and were not judged on "
                   f"speed: {', '.join(unjudged[:5])}{' ...' if len(unjudged) > 5 else ''}")
    out.append("\nNote: two runs show the spread of repetitions within a run, not from one run to the next, which "
               "is larger on a shared machine; `history check` judges against the spread of earlier runs.")
    for note in (power_note(verdicts, thresholds.alpha), load_note(new.benchmarks)):
        if note:
            out.append("\n" + note)
    out.append("\n" + summary(verdicts, changes, thresholds))
    return verdicts, changes, "\n".join(out)
