"""``golemm-verify theorems``: write one page ``theorems/<claim>.md`` per claim of the registry (the paper's
statements of Section 3 and Appendix A.1 with their checks), stating the bounded-exhaustive verdicts found."""

from __future__ import annotations

from ..core.errors import WorldFileError


def add_parser(subparsers) -> None:
    t = subparsers.add_parser("theorems", help="write theorems/<claim>.md from the registry")
    t.add_argument("--out", default="theorems", help="directory (default ./theorems)")
    t.add_argument("--exhaustive-dir", default="reports/exhaustive",
                   help="bounded-exhaustive summaries (<scope>.json) whose verdicts the pages state "
                   "(default ./reports/exhaustive; none there: no such line)")
    t.add_argument("--parametric-dir", default="reports/parametric",
                   help="parametric summaries (<scope>.json) whose verdicts the pages state "
                   "(default ./reports/parametric; none there: no such line)")
    t.set_defaults(func=run)


def run(args) -> int:
    from ..claims.reports import check_reports_directory, load_exhaustive_records
    from ..claims.theorem_docs import load_parametric_records, write_theorem_docs

    check_reports_directory(args.out)
    exhaustive = load_exhaustive_records(args.exhaustive_dir)
    try:
        for path in write_theorem_docs(args.out, exhaustive, load_parametric_records(args.parametric_dir)):
            print(path)
    except OSError as exc:
        raise WorldFileError(f"{args.out}: cannot write the theorem pages: {exc.strerror or exc}") from None
    return 0
