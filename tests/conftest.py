"""Set-up shared by every test file.

The suite runs in parallel processes (pytest-xdist, ``-n auto`` in ``pyproject.toml``) that
share Numba's compile cache, so a kernel one worker compiled is loaded by the other. Numba
writes a cache entry by reading the function's index, choosing a free data-file number and
writing both back, with no lock: two workers saving different signatures of one function at
the same moment can pick the same number, and an index entry would then name the other
signature's machine code (numba/numba#10128). Each worker therefore holds an exclusive lock on
the index while it saves.
"""
import os

from numba.core import caching

try:
    import fcntl
except ImportError:  # not POSIX: no file locks to take
    fcntl = None


def _saved_under_lock(save):
    def save_locked(self, key, data):
        with open(self._index_path + ".lock", "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                save(self, key, data)
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)
    return save_locked


if fcntl is not None and os.environ.get("PYTEST_XDIST_WORKER"):
    caching.IndexDataCacheFile.save = _saved_under_lock(caching.IndexDataCacheFile.save)
