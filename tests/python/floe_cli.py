"""What the Python tests share: the floe executable and scenes they run (environment FLOE,
FLOE_SOURCE_DIR), a runner that checks the exit code, and a test case with its own temp folder."""
import os
import shutil
import subprocess
import tempfile
import unittest

FLOE = os.environ.get("FLOE", "build/floe")
SOURCE = os.environ.get("FLOE_SOURCE_DIR", ".")
SCENES = os.path.join(SOURCE, "scenes")


def floe(*args, expect=0, mpiexec=None):
    """Runs `floe ARGS` (on 2 ranks under `mpiexec`); raises unless it exits `expect`."""
    cmd = ([mpiexec, "-np", "2", "--oversubscribe", "--allow-run-as-root"] if mpiexec else []) + [FLOE, *args]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if done.returncode != expect:
        raise AssertionError(f"{' '.join(cmd)} exited {done.returncode} (expected {expect}):\n{done.stdout}\n{done.stderr}")
    return done


class FolderTestCase(unittest.TestCase):
    """A test case with a temp folder, `cls.tmp`, removed after its tests."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="floe_test_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)
