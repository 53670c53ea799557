"""Command line: ``python -m lessonlib reproduce [--figures DIR]`` (:mod:`.teach.report`)."""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = argparse.ArgumentParser(prog="python -m lessonlib",
                                     description="lessonlib's headless tools.")
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("reproduce", help="print the paper's claims beside lessonlib's numbers")
    rep.add_argument("--figures", metavar="DIR", help="also write the key figures as PNG here")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    from .teach import report

    if args.figures:  # refuse a folder that cannot hold the figures before computing
        try:
            report.prepare_folder(args.figures)
        except ValueError as exc:
            parser.error(f"--figures: {exc}")
    for section in report.sections():  # each reading as soon as it is computed
        print(section, flush=True)
    if args.figures:
        for path in report.write_figures(args.figures):
            print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
