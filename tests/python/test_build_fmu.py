"""build-fmu: reproducible output, the documentation it writes, and clear
failures. Runs the release binary that tests/run.sh has just built."""

import os
import pathlib
import re
import subprocess
import zipfile

import fmpy
import numpy as np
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
    for value in ["4.55418", "14.75845", "4.55919", "21.86900"]:
        assert value in html, value
    # The bases against the exact roots, on the direct drive and on a hub:
    # the system basis exact at every N, a clamped basis's top mode not.
    for table in ("hub_inertia = 0 kg&middot;m&sup2;, tip_mass = 0.3 kg",
                  "hub_inertia = 0.5 kg&middot;m&sup2;, tip_mass = 0.3 kg"):
        assert table in html, table
    start = html.index("hub_inertia = 0 kg&middot;m&sup2;, tip_mass = 0.3 kg")
    rows = re.findall(r"<tr><td>(\d+)</td>((?:<td>[^<]*</td>){9})</tr>", html[start:])[:10]
    assert [int(n) for n, _ in rows] == list(range(1, 11))
    for n, cells in rows:
        values = [float(c) for c in re.findall(r"<td>([^<]*)</td>", cells)]
        assert all(abs(v) < 1e-11 for v in values[6:]), (n, values)  # system: omega[1], omega[N], residue
        if int(n) > 1:
            assert values[4] > 0.4 and values[5] > 1.0, (n, values)  # clamped_payload's top mode and residue
    assert "Limits" in html and "Errors" in html and "Model Exchange" in html


def test_an_unwritable_output_is_a_clear_error():
    r = build("--model", "FlexibleBeam", "--out", "/proc/no-such-dir/FlexibleBeam.fmu")
    assert r.returncode == 1
    assert "build-fmu: error: creating /proc/no-such-dir" in r.stderr


def test_a_missing_cargo_is_a_clear_error():
    env = dict(os.environ, CARGO="/nonexistent/cargo")
    r = build(env=env)
    assert r.returncode == 1
    assert "build-fmu: error: cannot run `/nonexistent/cargo metadata`" in r.stderr


MODELS = ["BeamController", "BouncingBall", "Dahlquist", "Feedthrough", "FlexibleBeam", "Resource", "Stair",
          "VanDerPol"]


def test_every_model_and_the_system_by_default(tmp_path):
    r = build("--out-dir", str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([f"{m}.fmu" for m in MODELS] + ["BeamSystem.ssp", "fmi3"])
    assert sorted(p.name for p in (tmp_path / "fmi3").iterdir()) == [f"{m}.fmu" for m in MODELS]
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
    assert "build-fmu: error: no model NoSuchModel in the workspace (known: " in r.stderr
    for m in MODELS:
        assert m in r.stderr, m
    assert "`build-fmu new NoSuchModel` writes one" in r.stderr
    r = build("--out", "x.fmu")
    assert r.returncode != 0 and "--model" in r.stderr


def test_a_target_fmi_names_no_platform_for_is_a_clear_error():
    r = build("--model", "Dahlquist", "--target", "wasm32-unknown-unknown")
    assert r.returncode == 1
    assert "build-fmu: error: wasm32-unknown-unknown: FMI 3.0 names no architecture for wasm32" in r.stderr


def test_this_machines_triple_packages_as_without_target(tmp_path):
    r = build("--model", "Dahlquist", "--target", "x86_64-unknown-linux-gnu", "--out", str(tmp_path / "D.fmu"))
    assert r.returncode == 0, r.stderr
    assert "binaries/linux64/Dahlquist.so" in zipfile.ZipFile(tmp_path / "D.fmu").namelist()
    assert "binaries/x86_64-linux/Dahlquist.so" in zipfile.ZipFile(tmp_path / "fmi3" / "D.fmu").namelist()


def rewritten(source, target, rename):
    """A copy of the FMU `source` with its entries renamed by `rename`: an
    FMU of the same build for another platform."""
    with zipfile.ZipFile(source) as z, zipfile.ZipFile(target, "w") as out:
        for name in z.namelist():
            out.writestr(rename(name), z.read(name))


def test_merge_unites_the_platforms_of_one_build_and_refuses_another_model(tmp_path):
    assert build("--model", "Dahlquist", "--out", str(tmp_path / "linux.fmu")).returncode == 0
    windows = tmp_path / "windows.fmu"
    rewritten(tmp_path / "linux.fmu", windows,
              lambda n: n.replace("linux64/Dahlquist.so", "win64/Dahlquist.dll"))
    r = build("merge", str(tmp_path / "linux.fmu"), str(windows), "--out", str(tmp_path / "both.fmu"))
    assert r.returncode == 0, r.stderr
    names = zipfile.ZipFile(tmp_path / "both.fmu").namelist()
    assert "binaries/linux64/Dahlquist.so" in names and "binaries/win64/Dahlquist.dll" in names
    # fmpy still loads and runs the merged FMU here.
    result = fmpy.simulate_fmu(str(tmp_path / "both.fmu"))
    assert result["x"][0] == 1.0
    # Another model (another GUID): refused.
    assert build("--model", "Stair", "--out", str(tmp_path / "stair.fmu")).returncode == 0
    r = build("merge", str(tmp_path / "linux.fmu"), str(tmp_path / "stair.fmu"), "--out", str(tmp_path / "x.fmu"))
    assert r.returncode == 1 and "has GUID" in r.stderr and "cannot be merged" in r.stderr
    # Two binaries for the same platform that differ: refused.
    other = tmp_path / "other.fmu"
    with zipfile.ZipFile(tmp_path / "linux.fmu") as z, zipfile.ZipFile(other, "w") as out:
        for name in z.namelist():
            out.writestr(name, z.read(name) + (b"!" if name.startswith("binaries/") else b""))
    r = build("merge", str(tmp_path / "linux.fmu"), str(other), "--out", str(tmp_path / "x.fmu"))
    assert r.returncode == 1 and "binaries/linux64/Dahlquist.so" in r.stderr and "same platform" in r.stderr


def test_new_writes_a_model_crate_that_tests_packages_and_runs_as_it_is(tmp_path):
    """The README's "Write your own FMU", step by step: `new`, the crate's
    test, packaging, fmpy's validation and both interfaces; nothing else of
    the workspace changes (Cargo.lock is restored: cargo records the new
    member there)."""
    import shutil
    name, package = "ScaffoldTestLag", "scaffold-test-lag"
    crate = ROOT / "fmu" / package
    lock = (ROOT / "Cargo.lock").read_bytes()
    assert not crate.exists(), f"{crate} is left from an earlier run"
    try:
        r = build("new", name)
        assert r.returncode == 0, r.stderr
        assert sorted(str(p.relative_to(crate)) for p in crate.rglob("*") if p.is_file()) == [
            "Cargo.toml", "documentation.html", "src/lib.rs"]
        cargo = os.environ.get("CARGO", "cargo")
        t = subprocess.run([cargo, "test", "-q", "-p", package], capture_output=True, text=True, cwd=ROOT)
        assert t.returncode == 0, t.stdout + t.stderr
        for check in (["fmt", "-p", package, "--", "--check"],
                      ["clippy", "-q", "-p", package, "--all-targets", "--", "-D", "warnings"]):
            c = subprocess.run([cargo, *check], capture_output=True, text=True, cwd=ROOT)
            assert c.returncode == 0, (check, c.stdout + c.stderr)
        out = tmp_path / f"{name}.fmu"
        r = build("--model", name, "--out", str(out))
        assert r.returncode == 0, r.stderr
        for path in (out, tmp_path / "fmi3" / f"{name}.fmu"):
            md = fmpy.read_model_description(str(path), validate=True)
            assert md.modelName == name
            for interface in ("CoSimulation", "ModelExchange"):
                y = fmpy.simulate_fmu(str(path), fmi_type=interface, stop_time=1.0)
                exact = 2.0 * (1.0 - np.exp(-1.0 / 0.5))
                # Euler at 1 ms (Co-Simulation: h t k u e^(-t/T) / (2 T^2)
                # = 5.4e-4 at t = 1 s), CVode (Model Exchange: far closer).
                bound = 6e-4 if interface == "CoSimulation" else 1e-4
                assert abs(y["y"][-1] - exact) < bound, (interface, y["y"][-1])
            html = zipfile.ZipFile(path).read("documentation/index.html").decode()
            assert "first-order lag" in html and "<code>T</code>" in html
        r = build("new", name)
        assert r.returncode == 1 and "exists" in r.stderr
        r = build("new", "no-identifier")
        assert r.returncode == 1 and "not a model identifier" in r.stderr
    finally:
        shutil.rmtree(crate, ignore_errors=True)
        (ROOT / "Cargo.lock").write_bytes(lock)
