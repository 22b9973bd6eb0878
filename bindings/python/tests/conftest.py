"""Shared fixtures: the corpus, the CLI to compare against, bundled scenes.

``tests/python.rs`` runs this suite from ``cargo test`` with ``VP4D_CLI``
(the freshly built ``vp4d`` program) and ``VP4D_CORPUS`` set; without them
the tests that need them are skipped, and that Rust test fails on any skip.
"""

import json
import os
import pathlib
import subprocess
from typing import Any, List

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def corpus() -> pathlib.Path:
    path = pathlib.Path(os.environ.get("VP4D_CORPUS", ROOT.parent / "shared/corpus/greedy-perspectives"))
    if not (path / "split/seq.yaml").is_file():
        pytest.skip(f"no GreedyPerspectives corpus at {path} (set VP4D_CORPUS)")
    return path


@pytest.fixture(scope="session")
def street() -> pathlib.Path:
    return ROOT / "examples/scenes/street.glb"


@pytest.fixture(scope="session")
def examples() -> pathlib.Path:
    return ROOT / "examples/scenarios"


class Cli:
    """The ``vp4d`` program: the results the Python package must equal."""

    def __init__(self, exe: str) -> None:
        self.exe = exe

    def run(self, *args: Any) -> str:
        out = subprocess.run([self.exe, *map(str, args)], capture_output=True, text=True)
        assert out.returncode == 0, f"vp4d {' '.join(map(str, args))} failed:\n{out.stdout}\n{out.stderr}"
        return out.stdout

    def json(self, *args: Any) -> Any:
        return json.loads(self.run(*args))


@pytest.fixture(scope="session")
def cli() -> Cli:
    exe = os.environ.get("VP4D_CLI")
    if not exe:
        pytest.skip("VP4D_CLI (the vp4d program) is not set")
    return Cli(exe)


def rows(faces: Any) -> List[tuple]:
    """Query records as comparable tuples."""
    return [(int(f["actor"]), int(f["face"]), float(f["pixels"]), float(f["ppa"])) for f in faces]
