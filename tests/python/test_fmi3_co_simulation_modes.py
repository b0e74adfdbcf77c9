"""FMI 3.0 Co-Simulation as a master may ask for it (sections 2.3.4, 4.2.1
and 4.2.2 of the standard are the oracle): Event Mode (eventModeUsed),
early return (earlyReturnAllowed) and the intermediate-update callback, on
the exporter's BouncingBall (the layer's default step), through fmpy's
FMU3Slave. The runs against the original BouncingBall are in
test_reference_fmus.py; here, what the standard says each call must do.
"""

import zipfile
from xml.etree import ElementTree

import fmpy
import pytest
from fmpy.fmi3 import FMU3Slave

from conftest import ROOT

BALL = ROOT / "target" / "fmu" / "fmi3" / "BouncingBall.fmu"
BEAM = ROOT / "target" / "fmu" / "fmi3" / "FlexibleBeam.fmu"
G = -9.81
DT = 1e-3  # BouncingBall's fixedInternalStepSize


def slave(path, messages, **kwargs):
    if not path.exists():
        pytest.fail(f"{path} does not exist: run `cargo run --release -p build-fmu` first")
    md = fmpy.read_model_description(str(path))
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=fmpy.extract(str(path)),
                    modelIdentifier=md.coSimulation.modelIdentifier)
    logger = lambda env, status, category, message: messages.append(message.decode())
    fmu.instantiate(loggingOn=True, logMessage=logger, **kwargs)
    return md, fmu


def initialized(path, messages, **kwargs):
    md, fmu = slave(path, messages, **kwargs)
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    return {v.name: v.valueReference for v in md.modelVariables}, fmu


def test_the_model_descriptions_say_which_model_serves_what():
    for path, served in [(BALL, "true"), (BEAM, "false")]:
        with zipfile.ZipFile(path) as z:
            cs = ElementTree.fromstring(z.read("modelDescription.xml")).find("CoSimulation")
        for capability in ("hasEventMode", "mightReturnEarlyFromDoStep",
                           "providesIntermediateUpdate", "canReturnEarlyAfterIntermediateUpdate"):
            assert cs.get(capability) == served, (path.name, capability)


def test_a_model_without_event_mode_refuses_event_mode_used():
    # Section 4.4: hasEventMode = false forces eventModeUsed = false.
    messages = []
    with pytest.raises(Exception):
        slave(BEAM, messages, eventModeUsed=True)
    assert any("eventModeUsed" in m and "hasEventMode = false" in m for m in messages), messages


def test_event_mode_follows_initialization_and_leads_to_step_mode():
    messages = []
    vr, fmu = initialized(BALL, messages, eventModeUsed=True)
    # Section 2.3.4: with eventModeUsed, fmi3ExitInitializationMode leads to
    # Event Mode: no fmi3DoStep before fmi3EnterStepMode.
    with pytest.raises(Exception):
        fmu.doStep(0.0, 0.01)
    assert any("fmi3DoStep is not allowed in state Event Mode" in m for m in messages), messages
    fmu.freeInstance()

    messages = []
    vr, fmu = initialized(BALL, messages, eventModeUsed=True)
    need_update, terminate, *_ = fmu.updateDiscreteStates()
    assert (need_update, terminate) == (False, False)
    fmu.enterStepMode()
    # Step Mode: fmi3EnterStepMode again is out of sequence (only from Event Mode).
    # Communication steps of one internal step: every bounce happens where
    # a step ends, so each is left to the master.
    t, events = 0.0, []
    while t < 1.2 - 1e-12:
        event, terminate, early, last = fmu.doStep(t, DT)
        # Without earlyReturnAllowed the step always reaches its end.
        assert not early and last == pytest.approx(t + DT, abs=1e-12)
        t = last
        if event:
            # An event at lastSuccessfulTime: the master handles it in Event
            # Mode (section 4.2.1), inputs and outputs available there.
            fmu.enterEventMode()
            h, v = fmu.getFloat64([vr["h"], vr["v"]])
            while fmu.updateDiscreteStates()[0]:
                pass
            h2, v2 = fmu.getFloat64([vr["h"], vr["v"]])
            events.append((t, h, v, h2, v2))
            fmu.enterStepMode()
    # The ball, dropped from 1 m, bounces at 0.453 s and 1.089 s (the
    # original's early returns, test_reference_fmus.py); Event Mode reverses
    # the speed (e = 0.7).
    assert [e[0] for e in events] == pytest.approx([0.453, 1.089], abs=1e-12)
    for t, h, v, h2, v2 in events:
        assert h <= 0.0 and v < 0.0 and h2 > 0.0 and v2 == pytest.approx(-0.7 * v, rel=1e-15)
    fmu.terminate()
    fmu.freeInstance()


def test_enter_event_mode_is_refused_without_event_mode_used():
    # Section 4.2.1: fmi3EnterEventMode must not be called when
    # fmi3InstantiateCoSimulation said eventModeUsed = fmi3False.
    messages = []
    _, fmu = initialized(BALL, messages)
    with pytest.raises(Exception):
        fmu.enterEventMode()
    assert any("eventModeUsed = fmi3False" in m for m in messages), messages
    # And fmi3EnterStepMode only comes after Event Mode.
    messages = []
    _, fmu = initialized(BALL, messages)
    with pytest.raises(Exception):
        fmu.enterStepMode()
    assert any("fmi3EnterStepMode is not allowed in state Step Mode" in m for m in messages), messages


def test_early_return_stops_at_the_bounce():
    messages = []
    vr, fmu = initialized(BALL, messages, earlyReturnAllowed=True)
    # One long step: it returns at the first bounce, with earlyReturn and the
    # bounce's time as lastSuccessfulTime (section 4.2.1), the bounce done.
    event, terminate, early, last = fmu.doStep(0.0, 1.0)
    assert (event, terminate, early) == (False, False, True)
    # Free fall by forward Euler at 1 ms: h reaches 0 after 452 steps
    # (1 − g·Δ²·n(n−1)/2 ≤ 0 first at n = 453).
    assert last == pytest.approx(0.453, abs=1e-12)
    h, v = fmu.getFloat64([vr["h"], vr["v"]])
    assert h > 0.0 and v > 0.0
    # The next step goes on from there.
    event, terminate, early, last2 = fmu.doStep(last, 0.01)
    assert not early and last2 == pytest.approx(last + 0.01, abs=1e-12)


def euler(h, v, steps):
    for s in steps:
        h, v = h + s * v, v + s * G
    return h, v


def test_the_intermediate_update_is_called_after_every_internal_step():
    for early_return_allowed in (False, True):
        calls = []

        def update(env, t, set_requested, get_allowed, finished, can_return_early, requested, at):
            calls.append((t, set_requested, get_allowed, finished, can_return_early))

        messages = []
        vr, fmu = initialized(BALL, messages, earlyReturnAllowed=early_return_allowed,
                              intermediateUpdate=update)
        event, terminate, early, last = fmu.doStep(0.0, 0.004)
        assert not early and last == 0.004
        # Section 4.2.2: intermediateUpdateTime within [t, t + h], never
        # decreasing; one call per finished internal step; no intermediate
        # variable (none is declared), so neither set nor get; early return
        # may be asked only when it is allowed.
        assert [c[0] for c in calls] == pytest.approx([0.001, 0.002, 0.003, 0.004], abs=1e-15)
        assert all(c[1:] == (False, False, True, early_return_allowed) for c in calls)
        fmu.freeInstance()


def test_an_early_return_asked_in_the_intermediate_update_ends_the_step_there():
    asked = 0.0025

    def update(env, t, set_requested, get_allowed, finished, can_return_early, requested, at):
        if can_return_early:
            requested[0] = True
            at[0] = asked

    messages = []
    vr, fmu = initialized(BALL, messages, earlyReturnAllowed=True, intermediateUpdate=update)
    event, terminate, early, last = fmu.doStep(0.0, 0.004)
    # Section 4.2.2: "If the earlyReturnTime is greater than the current
    # intermediateUpdateTime, the FMU may compute up to earlyReturnTime":
    # two internal steps, then a shortened one to 2.5 ms.
    assert (event, early, last) == (False, True, asked)
    h, v = fmu.getFloat64([vr["h"], vr["v"]])
    assert (h, v) == euler(1.0, 0.0, [DT, DT, asked - 2 * DT])
    # Asked for a time already passed (2.5 ms, at the first internal step
    # of the next doStep, 3.5 ms): the step returns at once after it.
    event, terminate, early, last = fmu.doStep(asked, 0.004)
    assert (early, last) == (True, pytest.approx(asked + DT, abs=1e-15))
    assert tuple(fmu.getFloat64([vr["h"], vr["v"]])) == euler(h, v, [DT])


def test_a_termination_asked_in_event_mode_reaches_the_next_step():
    # Stair's time events at each second, left to the master with
    # eventModeUsed; at 9 s fmi3UpdateDiscreteStates says terminateSimulation
    # (section 2.3.5). A master that steps on anyway (fmpy's does) is told
    # again by that fmi3DoStep, which computes nothing (section 4.2.1:
    # lastSuccessfulTime where the model stopped); a further step is refused.
    stair = ROOT / "target" / "fmu" / "fmi3" / "Stair.fmu"
    messages = []
    vr, fmu = initialized(stair, messages, eventModeUsed=True)
    need, terminate, _, _, defined, next_time = fmu.updateDiscreteStates()
    assert (need, terminate, defined, next_time) == (False, False, True, 1.0)
    fmu.enterStepMode()
    t = 0.0
    while not terminate:
        event, stop, early, t = fmu.doStep(t, next_time - t)
        # The time event where the step ends: left to the master, as the
        # original does.
        assert event and not (stop or early)
        fmu.enterEventMode()
        need, terminate, _, _, defined, next_time = fmu.updateDiscreteStates()
        fmu.enterStepMode()
    assert (t, fmu.getInt32([vr["counter"]])[0]) == (9.0, 10)
    event, stop, early, last = fmu.doStep(9.0, 0.2)
    assert (event, stop, early, last) == (False, True, False, 9.0)
    assert fmu.getInt32([vr["counter"]])[0] == 10
    with pytest.raises(Exception):
        fmu.doStep(9.0, 0.2)
    assert any("asked to terminate" in m for m in messages), messages
