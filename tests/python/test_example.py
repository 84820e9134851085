"""docs/examples/python_quickstart.py runs to the end (so the documented example cannot rot) and finds the planted
roll-off."""
import os
import subprocess
import sys

from conftest import source_path


def test_quickstart_example_runs():
    script = source_path("docs", "examples", "python_quickstart.py")
    p = subprocess.run([sys.executable, script], capture_output=True, text=True, env=dict(os.environ))
    assert p.returncode == 0, p.stderr
    assert "verdict: explained centrifugal_rolloff" in p.stdout
    assert "InputError: " in p.stdout and "did you mean 'max_fill'" in p.stdout
    assert "optimum:" in p.stdout
