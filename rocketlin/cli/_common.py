"""Shared pieces of the command line: exit codes."""

EXIT_OK, EXIT_CRITERIA, EXIT_BAD_INPUT = 0, 1, 2
