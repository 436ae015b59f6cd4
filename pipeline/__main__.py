"""``python -m pipeline`` / ``mechsweep``: with no task or experiment chosen, run ``paper``."""

from __future__ import annotations

import sys


def main() -> None:
    """Console entry point; exits non-zero if any run failed."""
    args = sys.argv[1:]
    if args and args[0] == "regress":
        from pipeline import regress

        sys.exit(regress.main(args[1:]))
    if args and args[0] == "nightly":
        from pipeline import nightly

        sys.exit(nightly.main(args[1:]))
    if args and args[0] == "report":
        from pipeline import report

        sys.exit(report.main(args[1:]))
    chosen = any(a.lstrip("+~").split("=")[0] in ("task", "experiment") for a in args)
    if not chosen and not any(a in ("--help", "-h", "--cfg", "-c", "--info") for a in args):
        sys.argv.append("experiment=paper")
    from pipeline.app import EXIT_CODES, app

    app()
    sys.exit(max(EXIT_CODES, default=0))


if __name__ == "__main__":
    main()
