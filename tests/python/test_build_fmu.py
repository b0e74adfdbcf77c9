"""build-fmu: reproducible output, the documentation it writes, and clear
failures. Runs the release binary that tests/run.sh has just built."""

import os
import pathlib
import re
import subprocess
import zipfile

import fmpy
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD_FMU = ROOT / "target" / "release" / "build-fmu"


def build(*args, env=None):
    if not BUILD_FMU.exists():
        pytest.fail(f"{BUILD_FMU} missing: run `cargo build --release -p build-fmu`")
    return subprocess.run([str(BUILD_FMU), *args], capture_output=True, text=True, env=env, cwd=ROOT)


def test_two_builds_give_the_same_model_description_and_guid(tmp_path):
    outs = [tmp_path / "a.fmu", tmp_path / "b.fmu"]
    for out in outs:
        r = build("--model", "FlexibleBeam", "--out", str(out))
        assert r.returncode == 0, r.stderr
        assert f"wrote {out}" in r.stdout and "GUID {" in r.stdout
    xml = [zipfile.ZipFile(o).read("modelDescription.xml") for o in outs]
    assert xml[0] == xml[1]
    names = sorted(zipfile.ZipFile(outs[0]).namelist())
    assert names == ["binaries/linux64/FlexibleBeam.so", "documentation/index.html", "modelDescription.xml"]
    # Same source, same compiler: the whole archive is byte-identical (fixed zip dates).
    assert outs[0].read_bytes() == outs[1].read_bytes()
    # The FMI 3.0 FMU of each build, beside it in fmi3/ with the same name.
    fmi3 = [tmp_path / "fmi3" / o.name for o in outs]
    assert sorted(zipfile.ZipFile(fmi3[0]).namelist()) == [
        "binaries/x86_64-linux/FlexibleBeam.so", "documentation/index.html", "modelDescription.xml"]
    assert zipfile.ZipFile(fmi3[0]).read("modelDescription.xml") == zipfile.ZipFile(fmi3[1]).read("modelDescription.xml")
    assert fmi3[0].read_bytes() == fmi3[1].read_bytes()


def test_documentation_lists_every_variable_and_the_reference_values(tmp_path):
    out = tmp_path / "doc.fmu"
    assert build("--model", "FlexibleBeam", "--out", str(out)).returncode == 0
    html = zipfile.ZipFile(out).read("documentation/index.html").decode()
    md = fmpy.read_model_description(str(out))
    # Every variable of the model description: a scalar by its name, the
    # elements of an array (name[1] ... name[20]) by its first and last.
    names = [v.name for v in md.modelVariables]
    arrays = {}
    for name in names:
        m = re.fullmatch(r"(.*)\[(\d+)\](\)?)", name)
        if m:
            arrays.setdefault(m.group(1) + "|" + (m.group(3) or ""), []).append(name)
        else:
            assert f"<code>{name}</code>" in html, name
    assert len(arrays) == 4, arrays.keys()
    for elements in arrays.values():
        assert f"<code>{elements[0]} … {elements[-1]}</code>" in html, elements
    for value in ["4.55418", "14.75845", "4.55919", "21.86900", "2.07504", "5.70189"]:
        assert value in html, value
    assert "Limits" in html and "Errors" in html and "Model Exchange" in html


def test_an_unwritable_output_is_a_clear_error():
    r = build("--model", "FlexibleBeam", "--out", "/proc/no-such-dir/FlexibleBeam.fmu")
    assert r.returncode == 1
    assert "build-fmu: error: creating /proc/no-such-dir" in r.stderr


def test_a_missing_cargo_is_a_clear_error():
    env = dict(os.environ, CARGO="/nonexistent/cargo")
    r = build(env=env)
    assert r.returncode == 1
    assert "build-fmu: error: cannot run `/nonexistent/cargo build`" in r.stderr


def test_every_model_and_the_system_by_default(tmp_path):
    r = build("--out-dir", str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["BeamController.fmu", "BeamSystem.ssp", "FlexibleBeam.fmu", "fmi3"]
    assert sorted(p.name for p in (tmp_path / "fmi3").iterdir()) == ["BeamController.fmu", "FlexibleBeam.fmu"]
    with zipfile.ZipFile(tmp_path / "BeamSystem.ssp") as z:
        # The system carries the very FMUs built beside it.
        assert z.read("resources/FlexibleBeam.fmu") == (tmp_path / "FlexibleBeam.fmu").read_bytes()
        assert z.read("resources/BeamController.fmu") == (tmp_path / "BeamController.fmu").read_bytes()
    html = zipfile.ZipFile(tmp_path / "BeamController.fmu").read("documentation/index.html").decode()
    for section in ("Timing", "Robustness", "Collocated design", "Pole-placement design", "Set-point", "Limits",
                    "Errors and recovery"):
        assert section in html, section


def test_an_unknown_model_or_a_lone_out_is_a_clear_error():
    r = build("--model", "NoSuchModel")
    assert r.returncode == 1
    assert "build-fmu: error: no model NoSuchModel (known: FlexibleBeam, BeamController)" in r.stderr
    r = build("--out", "x.fmu")
    assert r.returncode != 0 and "--model" in r.stderr
