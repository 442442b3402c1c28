"""Shared test setup: a persistent XLA compilation cache, SB3 logs kept in pytest's tmp, and
the repository's scripts (``benchmarks/``, ``experiments/``) importable by path."""

import importlib.util
import os
import sys
from pathlib import Path

import jax
import pytest

#: compiled XLA programs persist here between runs (a second run of the suite skips most
#: compiles); subprocesses the tests start find it through the environment
ROOT = Path(__file__).resolve().parents[1]
JAX_CACHE = ROOT / ".cache" / "jax"
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", str(JAX_CACHE))
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "1")
jax.config.update("jax_compilation_cache_dir", os.environ["JAX_COMPILATION_CACHE_DIR"])
jax.config.update("jax_persistent_cache_min_compile_time_secs",
                  float(os.environ["JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS"]))


@pytest.fixture(autouse=True, scope="session")
def _sb3_logs_in_pytest_tmp(tmp_path_factory):
    """SB3 models made without a log folder create ``$TMPDIR/SB3-<date>`` each: keep them in
    pytest's own temporary directory instead of littering the system's."""
    old = os.environ.get("SB3_LOGDIR")
    os.environ["SB3_LOGDIR"] = str(tmp_path_factory.mktemp("sb3_logs"))
    yield
    if old is None:
        os.environ.pop("SB3_LOGDIR", None)
    else:
        os.environ["SB3_LOGDIR"] = old


@pytest.fixture(scope="session")
def load_script():
    """``load_script("experiments/NAME.py")``: that script imported as a module (its ``main``
    not run), for tests of a script's pieces."""
    def load(relpath: str):
        path = ROOT / relpath
        spec = importlib.util.spec_from_file_location(path.stem, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = mod   # registered first, as an import does (dataclasses look it up)
        spec.loader.exec_module(mod)
        return mod
    return load
