import os
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(pathlib.Path(__file__).parent))


@pytest.fixture(scope="session")
def fmu_path():
    """The FMU under test: $FLEXIBLE_BEAM_FMU, else target/fmu/FlexibleBeam.fmu (built by tests/run.sh)."""
    path = pathlib.Path(os.environ.get("FLEXIBLE_BEAM_FMU", ROOT / "target" / "fmu" / "FlexibleBeam.fmu"))
    if not path.exists():
        pytest.fail(f"{path} does not exist: run `cargo run --release -p build-fmu` first")
    return str(path)
