"""Shared fixtures: the committed fixture files (python-control/scipy values, read as JSON: no python-control
at test time) and the CLI binary the Rust tests built."""

import json
import os
import pathlib
import shutil

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
LTI_DATA = ROOT / "crates" / "lti" / "tests" / "data"
CONTROL_DATA = ROOT / "crates" / "control" / "tests" / "data"


def load(path: pathlib.Path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


@pytest.fixture(scope="session")
def lti_fixture():
    return lambda name: load(LTI_DATA / f"{name}.json")


@pytest.fixture(scope="session")
def lq_fixture():
    return load(CONTROL_DATA / "lq_fixtures.json")


@pytest.fixture(scope="session")
def cefas_bin():
    """The `cefas` binary: $CEFAS_BIN, target/debug/cefas (what `cargo test --workspace` builds) or PATH.
    Missing, the CLI comparisons are skipped, unless CEFAS_REQUIRE_CLI=1 (CI), where they fail."""
    cands = [os.environ.get("CEFAS_BIN"), str(ROOT / "target" / "debug" / "cefas"), shutil.which("cefas")]
    for c in cands:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    if os.environ.get("CEFAS_REQUIRE_CLI") == "1":
        pytest.fail("no cefas binary (build it: cargo build, or set CEFAS_BIN)")
    pytest.skip("no cefas binary (cargo build, or set CEFAS_BIN)")
