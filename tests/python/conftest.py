"""Shared fixtures of the Python module's tests: the auger executable and the source tree (from the environment CTest
sets: AUGER_EXE, AUGER_SOURCE_DIR; PYTHONPATH points at build/<preset>/python), and a helper that runs the CLI."""
import json
import math
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("AUGER_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def source_path(*parts):
    return os.path.join(SOURCE_DIR, *parts)


@pytest.fixture(scope="session")
def cli():
    """cli(args...) runs the auger executable and returns (exit code, stdout, stderr)."""
    exe = os.environ.get("AUGER_EXE")
    if not exe:
        pytest.fail("AUGER_EXE is not set (run the tests through ctest, or set it to build/<preset>/auger)")

    def run(*args):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True, cwd=SOURCE_DIR)
        return p.returncode, p.stdout, p.stderr
    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """cli_json(args...) runs the auger executable with --format json and returns the parsed output."""
    def run(*args):
        code, out, err = cli(*args, "--format", "json")
        assert code == 0, err
        return json.loads(out)
    return run


def assert_same(expected, actual, rtol=1e-12, path="$"):
    """Recursive equality of JSON-like values, numbers to a relative tolerance (None matches NaN)."""
    if isinstance(expected, dict):
        assert isinstance(actual, dict), path
        assert list(expected.keys()) == list(actual.keys()), path
        for k in expected:
            assert_same(expected[k], actual[k], rtol, path + "." + k)
    elif isinstance(expected, list):
        assert isinstance(actual, list) and len(expected) == len(actual), path
        for i, (e, a) in enumerate(zip(expected, actual)):
            assert_same(e, a, rtol, "%s[%d]" % (path, i))
    elif isinstance(expected, bool) or isinstance(expected, str) or expected is None:
        if expected is None and isinstance(actual, float):
            assert math.isnan(actual), path
        else:
            assert expected == actual, path
    else:
        assert isinstance(actual, (int, float)) and not isinstance(actual, bool), path
        assert actual == pytest.approx(expected, rel=rtol, abs=0.0 if expected else 1e-300), path
