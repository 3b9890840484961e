"""`python -m nsbench [overrides]`: one run, or a sweep with +sweep=NAME."""

import sys


def _entry() -> None:
    from nsbench import cli

    try:
        cli.main()
    except SystemExit as exc:
        # Hydra reports composition errors (unknown group option, unknown key) with exit 1
        # before our task starts; they are config errors like ours, so they exit 2 too.
        if exc.code == 1 and not cli.TASK_STARTED:
            sys.exit(2)
        raise


if __name__ == "__main__":
    _entry()
