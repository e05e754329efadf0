"""Session-wide test settings: the figure cache of ``rocketlin report`` goes to a temporary
folder, never the user's ``~/.cache``."""

import os
import tempfile

import pytest


@pytest.fixture(autouse=True, scope="session")
def _figure_cache_in_a_temporary_folder():
    with tempfile.TemporaryDirectory(prefix="rocketlin-figure-cache-") as folder:
        old = os.environ.get("ROCKETLIN_CACHE_DIR")
        os.environ["ROCKETLIN_CACHE_DIR"] = folder
        yield
        if old is None:
            os.environ.pop("ROCKETLIN_CACHE_DIR", None)
        else:
            os.environ["ROCKETLIN_CACHE_DIR"] = old
