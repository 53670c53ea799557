"""Command line: ``python -m lessonlib reproduce [--figures DIR]`` and ``lessons DIR``.

``reproduce`` prints the paper's claims beside lessonlib's numbers (:mod:`.teach.report`);
``lessons DIR`` writes the student edition of the lessons and dashboards into ``DIR``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .teach._edition import write_edition


def _lessons_source() -> Path | None:
    """Return the lessons shipped in the wheel, or those of a source checkout (editable)."""
    here = Path(__file__).resolve().parent
    for folder in (here / "lessons", here.parent / "notebooks"):
        if any(folder.glob("[0-9][0-9]_*.ipynb")):
            return folder
    return None


def _write_lessons(parser: argparse.ArgumentParser, out: str) -> int:
    source, dest = _lessons_source(), Path(out)
    if source is None:
        parser.error("lessons: this installation holds no lessons (reinstall lessonlib)")
    if dest.exists() and (not dest.is_dir() or any(dest.iterdir())):
        parser.error(f"lessons: {dest} exists and is not an empty folder; choose a new one "
                     "(your work in a folder is never overwritten)")
    written = write_edition(source, dest)
    print(f"wrote {len(written)} notebooks (lessons and dashboards, no solutions) to {dest}")
    print("open them with:  python -m pip install 'jupyterlab>=4.2' && "
          f"jupyter lab {dest / '00_start_here.ipynb'}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = argparse.ArgumentParser(prog="python -m lessonlib",
                                     description="lessonlib's headless tools.")
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("reproduce", help="print the paper's claims beside lessonlib's numbers")
    rep.add_argument("--figures", metavar="DIR", help="also write the key figures as PNG here")
    les = sub.add_parser("lessons", help="write the lessons (student edition) into a new folder")
    les.add_argument("dir", metavar="DIR", help="a new or empty folder")
    args = parser.parse_args(argv)
    if args.command == "lessons":
        return _write_lessons(parser, args.dir)
    import matplotlib

    matplotlib.use("Agg")
    from .teach import report

    if args.figures:  # refuse a folder that cannot hold the figures before computing
        try:
            report._prepare_folder(args.figures)
        except ValueError as exc:
            parser.error(f"--figures: {exc}")
    for section in report.sections():  # each reading as soon as it is computed
        print(section, flush=True)
    if args.figures:
        for path in report._write_figures(args.figures):
            print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
