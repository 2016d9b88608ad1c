import argparse

import pytest


@pytest.fixture
def run_subcommand():
    """Runs one module's subcommand as ``ait.cli.main`` does, without importing the others (some
    of them are still being written)."""
    def run(module, *argv: str) -> int:
        parser = argparse.ArgumentParser(prog="ait")
        module.add_parser(parser.add_subparsers(required=True))
        args = parser.parse_args(argv)
        return args.func(args) or 0
    return run
