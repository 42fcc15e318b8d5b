"""python3 -m reports build|compare|history|table: see DESIGN.md's command-line contract.
Exit codes: 0 fine, 1 a regression was found, 2 unusable input."""

from __future__ import annotations

import argparse
import sys

from .load import ResultsError


def cmd_build(args):
    from .html import build_report

    out = build_report(args.results, args.out, args.history, args.stability)
    print(f"report written to {out / 'index.html'}")
    return 0


def cmd_compare(args):
    from .compare import Refused, compare_files

    try:
        verdicts, text = compare_files(args.base, args.new, args.threshold, args.alpha, args.force,
                                       warn=lambda m: print(m, file=sys.stderr))
    except Refused as e:
        print(f"reports compare: {e}", file=sys.stderr)
        return 2
    print(text)
    return 1 if any(v.verdict == "regression" for v in verdicts) else 0


def cmd_history(args):
    from . import history

    if args.action == "add":
        run_id = history.add(args.results, args.db)
        print(f"{args.results}: added to {args.db} as run {run_id}")
        return 0
    regressed, text = history.check(args.results, args.db, args.window, args.threshold, args.alpha)
    print(text)
    return 1 if regressed else 0


def cmd_table(args):
    from .table import speed_table

    print(speed_table(args.results, args.baseline, warn=lambda m: print(m, file=sys.stderr)))
    return 0


def fraction(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not 0 <= v < 1:
        raise argparse.ArgumentTypeError(f"{v} is outside [0, 1)")
    return v


def positive_int(text):
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"'{text}' is not a positive integer")
    return int(text)


def parser():
    p = argparse.ArgumentParser(prog="python3 -m reports", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    b = sub.add_parser("build", help="write an HTML report with plots")
    b.add_argument("results", nargs="+", help="result files of raybench bench")
    b.add_argument("--out", required=True, help="report folder (replaced as a whole when done)")
    b.add_argument("--history", help="history database: adds history.html")
    b.add_argument("--stability", help="JSON of `raybench stability --out`: adds stability.html")
    b.set_defaults(run=cmd_build)

    def tests(sp):
        sp.add_argument("--threshold", type=fraction, default=0.05, help="relative slowdown that counts (0.05)")
        sp.add_argument("--alpha", type=fraction, default=0.05, help="significance level of the MWU test (0.05)")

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
    h.add_argument("--window", type=positive_int, default=5, help="earlier runs to compare with (check; 5)")
    tests(h)
    h.set_defaults(run=cmd_history)

    t = sub.add_parser("table", help="print the speed table: every structure as a ratio to a baseline (Markdown)")
    t.add_argument("results", nargs="+", help="result files of raybench bench")
    t.add_argument("--baseline", default="embree:quality=medium",
                   help="the spec, as the sweep names it, to divide by (embree:quality=medium)")
    t.set_defaults(run=cmd_table)
    return p


def main(argv=None):
    from .history import HistoryError

    args = parser().parse_args(argv)
    try:
        return args.run(args)
    except (ResultsError, HistoryError) as e:
        print(f"reports {args.command}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
