import os
import subprocess
import sys

import pytest

os.environ.setdefault("NUMBA_NUM_THREADS", "1")


def run_cli(*args, cwd=None, timeout=600):
    """Run the `sandslug` console script as a user would; returns CompletedProcess."""
    return subprocess.run([sys.executable, "-m", "sandslug.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=timeout)


@pytest.fixture
def cli():
    return run_cli
