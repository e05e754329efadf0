"""Sub-commands of ``rocketlin``: one module each, each with ``register(subparsers)``."""
