"""``python -m rocketlin``: the same as the ``rocketlin`` command."""

from .cli import main

if __name__ == "__main__":
    raise SystemExit(main())
