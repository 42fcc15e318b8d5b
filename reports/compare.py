"""Comparing two runs: per benchmark the change in median real time and a
two-sided Mann-Whitney U test over the repetitions. A regression is slower
by more than the threshold with p < alpha; an improvement likewise faster."""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass

from scipy.stats import mannwhitneyu

from .model import load_results


@dataclass(frozen=True)
class Verdict:
    name: str
    base_ms: float  # the baseline's median
    new_ms: float
    n_base: int
    n_new: int
    p: float  # nan when a side has no repetitions to test
    change: float  # new / base - 1: positive is slower
    verdict: str  # "regression", "improvement" or "same"


def smallest_p(n1: int, n2: int) -> float:
    """The smallest two-sided p the exact Mann-Whitney U test can give: both
    samples completely separated, 2 / C(n1 + n2, n1)."""
    return min(1.0, 2.0 / math.comb(n1 + n2, n1)) if n1 and n2 else 1.0


def judge(name, base, new, threshold, alpha, base_ms=None) -> Verdict:
    """base, new: real times of the repetitions. base_ms overrides the
    baseline's median (history: the median of earlier runs' medians)."""
    base_ms = statistics.median(base) if base_ms is None else base_ms
    new_ms = statistics.median(new)
    p = float(mannwhitneyu(base, new, alternative="two-sided").pvalue) if len(base) and len(new) else math.nan
    if len(set(base) | set(new)) == 1:
        p = 1.0  # identical samples: scipy gives nan, there is no difference
    change = new_ms / base_ms - 1.0 if base_ms > 0 else 0.0
    significant = p < alpha
    verdict = ("regression" if significant and change > threshold else
               "improvement" if significant and change < -threshold else "same")
    return Verdict(name, base_ms, new_ms, len(base), len(new), p, change, verdict)


def markdown_table(verdicts, base_title="base", new_title="new") -> str:
    lines = [f"| benchmark | {base_title} median (ms) | {new_title} median (ms) | change | p (MWU) | n | verdict |",
             "|---|---:|---:|---:|---:|---:|---|"]
    for v in verdicts:
        mark = {"regression": "**REGRESSION**", "improvement": "improvement"}.get(v.verdict, "")
        lines.append(f"| {v.name} | {v.base_ms:.4g} | {v.new_ms:.4g} | {v.change:+.1%} | {v.p:.3g} | "
                     f"{v.n_base} vs {v.n_new} | {mark} |")
    return "\n".join(lines)


def power_note(verdicts, alpha) -> str | None:
    """Says when too few repetitions make p < alpha unreachable."""
    weak = [v for v in verdicts if smallest_p(v.n_base, v.n_new) >= alpha]
    if not weak:
        return None
    worst = min(weak, key=lambda v: (v.n_base, v.n_new))
    return (f"Note: with {worst.n_base} vs {worst.n_new} repetitions the smallest p a two-sided Mann-Whitney U test "
            f"can give is {smallest_p(worst.n_base, worst.n_new):.3g}, not below alpha = {alpha}: "
            f"{len(weak)} benchmark(s) cannot be flagged at all. Run more repetitions (5 vs 5 reaches 0.0079).")


class Refused(Exception):
    """Inputs that can be read but not compared (exit 2)."""


def compare_files(base_path, new_path, threshold=0.05, alpha=0.05, force=False, warn=print):
    """Returns (verdicts, report text); raises ResultsError or Refused."""
    base, new = load_results(base_path, warn), load_results(new_path, warn)
    mb, mn = base.context.get("machine_fingerprint"), new.context.get("machine_fingerprint")
    if mb != mn and not force:
        raise Refused(f"{new_path}: measured on another machine than {base_path} (machine_fingerprint {mn} vs {mb}; "
                      f"CPUs '{new.context.get('cpu_model')}' vs '{base.context.get('cpu_model')}'); "
                      "timings from different machines are not comparable (--force compares them anyway)")
    new_by_name = {b.name: b for b in new.benchmarks}
    common = [b for b in base.benchmarks if b.name in new_by_name]
    if not common:
        raise Refused(f"{base_path} and {new_path} have no benchmark in common")
    verdicts = [judge(b.name, b.real_time_ms, new_by_name[b.name].real_time_ms, threshold, alpha) for b in common]
    out = [markdown_table(verdicts)]
    if mb != mn:
        out.append(f"\nWarning: different machines ({mb} vs {mn}), compared because of --force.")
    only = len(base.benchmarks) + len(new.benchmarks) - 2 * len(common)
    if only:
        out.append(f"\n{only} benchmark(s) are in only one of the files and were not compared.")
    note = power_note(verdicts, alpha)
    if note:
        out.append("\n" + note)
    counts = {k: sum(v.verdict == k for v in verdicts) for k in ("regression", "improvement")}
    out.append(f"\n{counts['regression']} regression(s), {counts['improvement']} improvement(s) among "
               f"{len(verdicts)} benchmarks (threshold {threshold:.0%}, alpha {alpha}).")
    return verdicts, "\n".join(out)
