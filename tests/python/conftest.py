import os
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(pathlib.Path(__file__).parent))


def built(variable, name):
    path = pathlib.Path(os.environ.get(variable, ROOT / "target" / "fmu" / name))
    if not path.exists():
        pytest.fail(f"{path} does not exist: run `cargo run --release -p build-fmu` first")
    return str(path)


@pytest.fixture(scope="session")
def fmu_path():
    """The FMU under test: $FLEXIBLE_BEAM_FMU, else target/fmu/FlexibleBeam.fmu (built by tests/run.sh)."""
    return built("FLEXIBLE_BEAM_FMU", "FlexibleBeam.fmu")


@pytest.fixture(scope="session")
def controller_path():
    """$BEAM_CONTROLLER_FMU, else target/fmu/BeamController.fmu."""
    return built("BEAM_CONTROLLER_FMU", "BeamController.fmu")


@pytest.fixture(scope="session")
def ssp_path():
    """$BEAM_SYSTEM_SSP, else target/fmu/BeamSystem.ssp."""
    return built("BEAM_SYSTEM_SSP", "BeamSystem.ssp")


@pytest.fixture(scope="session")
def fmu3_path():
    """$FLEXIBLE_BEAM_FMU3, else target/fmu/fmi3/FlexibleBeam.fmu."""
    return built("FLEXIBLE_BEAM_FMU3", "fmi3/FlexibleBeam.fmu")


@pytest.fixture(scope="session")
def controller3_path():
    """$BEAM_CONTROLLER_FMU3, else target/fmu/fmi3/BeamController.fmu."""
    return built("BEAM_CONTROLLER_FMU3", "fmi3/BeamController.fmu")
