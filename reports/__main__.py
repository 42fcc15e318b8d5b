"""python3 -m reports build|compare|history|table|advise|merge: see DESIGN.md's
command-line contract. Exit codes: 0 fine, 1 a regression was found (or advise
or merge refused), 2 unusable input."""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys

from . import history, interrupt, trial
from .advise import Refused as AdviceRefused
from .advise import Request, advise, render
from .compare import METRIC_CHOICES, Refused, Thresholds, compare_files, has_regression
from .history import HistoryError
from .html import Selection, build_report
from .merge import merge_files
from .model import BASELINE, QUERIES, ResultsError, load_results
from .table import speed_table


def cmd_build(args):
    selection = Selection(*(tuple(v or ()) for v in (args.scene, args.spec, args.query)))
    out = build_report(args.results, args.out, args.history, args.stability, selection, args.csv, args.remeasured)
    print(f"report written to {out / 'index.html'}")
    return 0


def thresholds(args) -> Thresholds:
    return Thresholds(args.threshold, args.alpha, args.build_threshold, args.memory_threshold, args.prediction,
                      instructions=args.instructions_threshold)


def cmd_compare(args):
    try:
        verdicts, changes, text = compare_files(args.base, args.new, thresholds(args), args.metric, args.force,
                                                warn=lambda m: print(m, file=sys.stderr))
    except Refused as e:
        print(f"reports compare: {e}", file=sys.stderr)
        return 2
    print(text)
    return 1 if has_regression(verdicts, changes) else 0


def cmd_history(args):
    if args.action == "add":
        run_id = history.add(args.results, args.db)
        print(f"{args.results}: added to {args.db} as run {run_id}")
        return 0
    regressed, text = history.check(args.results, args.db, args.window, thresholds(args), args.metric,
                                    suspects=args.suspects)
    print(text)
    return 1 if regressed else 0


def cmd_trial(args):
    print(trial.run_trial(args.raybench, args.runs, args.window, thresholds(args),
                          progress=lambda m: print(m, file=sys.stderr)))
    return 0


def cmd_table(args):
    print(speed_table(args.results, args.baseline, warn=lambda m: print(m, file=sys.stderr)))
    return 0


def cmd_advise(args):
    """Every refusal exits 1, unusable input included (as `raybench advise` did)."""
    request = Request(args.results, args.scene, args.tris, args.rays, args.query, args.max_error, args.threads)
    try:
        print(render(advise(load_results(args.results), request)))
    except (ResultsError, AdviceRefused) as e:
        print(f"reports advise: {e}", file=sys.stderr)
        return 1
    return 0


def cmd_merge(args):
    """Every refusal exits 1, unusable input included (as `raybench merge` did)."""
    try:
        merge_files(args.inputs, args.out, args.partial)
    except ResultsError as e:
        print(f"reports merge: {e}", file=sys.stderr)
        return 1
    return 0


def positive_int(text):
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"'{text}' is not a positive integer")
    return int(text)


def count(text):
    if not text.isdigit():
        raise argparse.ArgumentTypeError(f"'{text}' is not a non-negative integer")
    return int(text)


def number(low, high, low_open=False, high_open=False):
    """An argparse type: a number in the interval from low to high."""
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
        if not (low < v if low_open else low <= v) or not (v < high if high_open else v <= high):
            raise argparse.ArgumentTypeError(f"{v} is outside {'(' if low_open else '['}{low:g}, {high:g}"
                                             f"{')' if high_open else ']'}")
        return v

    return parse


fraction = number(0, 1, high_open=True)
nonnegative = number(0, math.inf, high_open=True)


def threads(text):
    v = positive_int(text)
    if v > 1024:
        raise argparse.ArgumentTypeError(f"{v} is outside [1, 1024]")
    return v


def parser():
    p = argparse.ArgumentParser(prog="python3 -m reports", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    b = sub.add_parser("build", help="write an HTML report with plots")
    b.add_argument("results", nargs="+", help="result files of raybench bench")
    b.add_argument("--out", required=True, help="report folder (replaced as a whole when done)")
    b.add_argument("--history", help="history database: adds history.html")
    b.add_argument("--remeasured", metavar="RERUN", help="with --history: the nightly's re-run of the newest run's "
                   "suspects, on which their speed and build time are judged")
    b.add_argument("--stability", help="JSON of `raybench stability --out`: adds stability.html")
    b.add_argument("--csv", metavar="DIR", help="also write DIR/benchmarks.csv: a row per benchmark shown")
    b.add_argument("--scene", action="append", metavar="NAME",
                   help="show only this scene (and its simplified meshes); repeat for more")
    b.add_argument("--spec", action="append", metavar="SPEC",
                   help="show only this structure: as the sweep wrote it, canonical, or a family; repeat for more")
    b.add_argument("--query", action="append", choices=QUERIES, help="show only this query; repeat for both")
    b.set_defaults(run=cmd_build)

    def tests(sp, metric=True):
        t = Thresholds()
        if metric:
            sp.add_argument("--metric", choices=METRIC_CHOICES, default="auto",
                            help="what speed is judged on: wall, cpu (tracing threads' CPU time), ratio (to the "
                                 "sweep's baseline traced interleaved), instructions (per ray, from bench "
                                 "--instructions), auto (instructions, else ratio, else cpu, else wall: the default)")
        sp.add_argument("--threshold", type=fraction, default=t.speed, help=f"relative slowdown that counts ({t.speed})")
        sp.add_argument("--alpha", type=fraction, default=t.alpha, help=f"significance level of the MWU test ({t.alpha})")
        sp.add_argument("--build-threshold", type=nonnegative, default=t.build,
                        help=f"relative increase of build_seconds that counts ({t.build})")
        sp.add_argument("--memory-threshold", type=nonnegative, default=t.memory,
                        help=f"relative increase of memory_bytes that counts ({t.memory})")
        sp.add_argument("--instructions-threshold", type=nonnegative, default=t.instructions,
                        help="relative change of an instruction count (per ray traced, per triangle built) that "
                             f"counts ({t.instructions})")
        sp.add_argument("--prediction", type=fraction, default=t.prediction,
                        help="against a history of 3 or more runs: a change must also leave this one-sided "
                             f"prediction interval of their medians ({t.prediction})")

    c = sub.add_parser("compare", help="compare two result files; exit 1 on a regression")
    c.add_argument("base")
    c.add_argument("new")
    tests(c)
    c.add_argument("--force", action="store_true", help="compare results from different machines")
    c.set_defaults(run=cmd_compare)

    h = sub.add_parser("history", help="the run history in SQLite")
    h.add_argument("action", choices=["add", "check"])
    h.add_argument("results")
    h.add_argument("--db", required=True, help="SQLite file (created if missing)")
    h.add_argument("--window", type=positive_int, default=10, help="earlier runs to compare with (check; 10)")
    h.add_argument("--suspects", help="check: write here, as JSON, the regressions a re-run could refute (speed, "
                                      "build time) and whether any other was found (scripts/nightly re-measures)")
    tests(h)
    h.set_defaults(run=cmd_history)

    tr = sub.add_parser("trial", help="measure how far this machine's verdicts can be trusted (real runs)")
    tr.add_argument("--raybench", default="build/bin/raybench", help="the program (build/bin/raybench)")
    tr.add_argument("--runs", type=positive_int, default=10, help="identical runs, as many costlier ones (10)")
    tr.add_argument("--window", type=positive_int, default=10, help="earlier runs each is checked against (10)")
    tests(tr, metric=False)  # the trial tries every metric
    tr.set_defaults(run=cmd_trial)

    t = sub.add_parser("table", help="print the speed table: every structure as a ratio to a baseline (Markdown)")
    t.add_argument("results", nargs="+", help="result files of raybench bench")
    t.add_argument("--baseline", default=BASELINE, help=f"the structure to divide by: the spec as the sweep wrote it, or its family with some of "
                   f"its parameters (default {BASELINE})")
    t.set_defaults(run=cmd_table)

    a = sub.add_parser("advise", help="the cheapest measured configuration for a scene that is accurate enough")
    a.add_argument("--results", required=True, help="a raybench bench result file")
    a.add_argument("--scene", required=True, help="scene name from the sweep; NAME@ratio: that simplified mesh alone")
    a.add_argument("--tris", type=count, help="scene size, when it was measured at several")
    a.add_argument("--rays", type=number(0, math.inf, low_open=True, high_open=True),
                   help="rays traced per build (default: the scene's needs, else 1e6)")
    a.add_argument("--query", choices=QUERIES, help="closest or any (default: the scene's needs, else closest)")
    a.add_argument("--max-error", type=number(0, 1),
                   help="largest acceptable fraction of wrong answers, and for a simplified mesh of p99 hit "
                        "distance / scene diagonal (default: the scene's needs, else 0)")
    a.add_argument("--threads", type=threads, default=1, help="thread count the results were measured with (1)")
    a.set_defaults(run=cmd_advise)

    m = sub.add_parser("merge", help="join the result files of a sweep's shards")
    m.add_argument("inputs", nargs="+", metavar="RESULTS.json", help="the shards' result files")
    m.add_argument("--out", required=True, help="the merged result file (written atomically)")
    m.add_argument("--allow-partial", dest="partial", action="store_true",
                   help="merge even when shards of the sweep are missing; the merged context's shard says which")
    m.set_defaults(run=cmd_merge)
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    try:
        return args.run(args)
    except (ResultsError, HistoryError) as e:
        print(f"reports {args.command}: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader of stdout left (`| head`): not an error of the command
        raise
    except OSError as e:  # a file the command reads or writes, without a message of its own: one line all the same
        print(f"reports {args.command}: {e.filename or ''}{': ' if e.filename else ''}{e.strerror or e}",
              file=sys.stderr)
        return 2


def run_command():
    """main() as a process: a signal ends it after the cleanup, by the
    signal's default action (as raybench does; the shell says 128 + N) and
    without a traceback. An ignored signal stays ignored (nohup). Output
    into a pipe whose reader has left ends it as SIGPIPE ends any program,
    silently."""
    interrupt.install()
    try:
        code = main()
        interrupt.check()  # a signal whose exception Python dropped
        sys.stdout.flush()  # here, not at exit, where a reader that left could not be handled
        return code
    except (KeyboardInterrupt, interrupt.Signalled, BrokenPipeError) as e:
        signum = {KeyboardInterrupt: signal.SIGINT, BrokenPipeError: signal.SIGPIPE}.get(type(e)) or e.signum
        # Python's own flush of stdout at exit would fail again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        signal.signal(signum, signal.SIG_DFL)
        os.kill(os.getpid(), signum)
        raise  # not reached: the signal's default action ends the process


if __name__ == "__main__":
    sys.exit(run_command())
