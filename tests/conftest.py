"""The whole suite's fixtures: a compiled cache of the run's own, shared by its workers.

Every JIT-compiled integrator a test builds goes through
:mod:`planetias.infrastructure.compiled_cache`,
whose folder is ``$PLANETIAS_CACHE_DIR``. The suite points it at a folder under pytest's base
temporary folder, before the first test of each worker, so that a run never writes the user's
``~/.cache`` and compiles each model once: under pytest-xdist every worker's base folder
(``pytest-N/popen-gwK``) sits in the run's one ``pytest-N``, and the cache goes there. The
variable is set in ``os.environ``, so subprocesses and dask workers that a test starts inherit
it; pytest removes old base folders (the last three runs are kept), the cache with them.
"""

from __future__ import annotations

import os

import pytest

from planetias.infrastructure.compiled_cache import CACHE_ENV


@pytest.fixture(scope="session", autouse=True)
def run_compiled_cache(tmp_path_factory):
    """The run's compiled-cache root [path], in ``$PLANETIAS_CACHE_DIR`` for the session."""
    base = tmp_path_factory.getbasetemp()
    root = (base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base) / "compiled-cache"
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(CACHE_ENV, str(root))
        yield root
