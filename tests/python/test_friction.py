"""FlexibleBeam's hub friction (system.md) in fmpy against the independent
event-located reference (friction_reference.py): the hub slips under a
torque above the friction, stops, sticks while the torque that holds it is
within the friction, and breaks away again; zero friction is the
frictionless FMU bit for bit; Model Exchange finds the same stops and
breakaways through its event indicator; what is not served yet is refused
by name."""

import numpy as np
import pytest
from fmpy import simulate_fmu

from cosim import Unit
from friction_reference import OUTPUTS, FrictionReference
from reference import Params, Reference

STEP = 0.003


def run(fmu_path, p: Params, friction, inputs):
    """The FMU stepped at STEP with tau_in = inputs[k] over step k: the
    OUTPUTS at every communication point."""
    unit = Unit(fmu_path, "friction", {**p.start_values(), "hub_friction": friction})
    vrs = [unit.vr(o) for o in OUTPUTS]
    rows = []
    try:
        for k, u in enumerate(inputs):
            unit.fmu.setReal([unit.vr("tau_in")], [u])
            rows.append(unit.fmu.getReal(vrs))
            unit.fmu.doStep(k * STEP, STEP)
        unit.fmu.setReal([unit.vr("tau_in")], [inputs[-1]])
        rows.append(unit.fmu.getReal(vrs))
    finally:
        unit.free()
    return np.array(rows)


CASES = [
    # The 0.5 kg.m2 hub with a payload: a push above the friction, then a
    # pull below it: the hub slips, stops and sticks while the beam rings.
    (Params(n_modes=4, tip_mass=0.1, hub_inertia=0.5), 0.02, [(0.8, 0.1), (3.0, -0.01)]),
    # The direct drive: the beam's ringing alone makes the holding torque
    # pass the friction, and the hub slips and sticks again and again.
    (Params(n_modes=3), 0.005, [(0.5, 0.05), (2.5, 0.0)]),
    # With the pole placement's feedback and viscous friction too.
    (Params(n_modes=3, hub_inertia=0.5, control_enabled=True, hub_damping=0.05), 0.05, [(1.0, 0.3), (3.0, 0.0)]),
]


@pytest.mark.parametrize("p, friction, profile", CASES, ids=["hub", "direct", "closed"])
def test_stick_and_slip_match_the_event_located_reference(fmu_path, p, friction, profile):
    steps = round(profile[-1][0] / STEP)
    times = np.arange(steps + 1) * STEP
    inputs = np.array([next(u for end, u in profile if t < end - 1e-9) for t in times[:-1]])
    got = run(fmu_path, p, friction, inputs)
    reference = FrictionReference(Reference(p), friction)
    states, phases, events = reference.simulate(times, inputs)
    expected = np.array([reference.outputs(z, u, ph)
                         for z, u, ph in zip(states, np.append(inputs, inputs[-1]), phases)])
    # The run has both phases and several transitions.
    assert 0 in phases and any(phases != 0) and len(events) >= 2, events
    for j, name in enumerate(OUTPUTS):
        peak = np.max(np.abs(expected[:, j]))
        err = np.max(np.abs(got[:, j] - expected[:, j]))
        # Exact segments against DOP853 at 1e-12 with its own event
        # location: 2.7e-12 of the peak is reached (the direct drive's hub
        # rate, 20 transitions), 1e-13 for most.
        assert err <= 1e-10 * peak, f"{name}: {err:.3e} of peak {peak:.3e} ({len(events)} transitions)"
    # Stuck, the hub does not move: its rate, a sum over the modal state,
    # is 0 to that sum's rounding (5e-19 rad/s reached, of rates of 0.1),
    # and its angle keeps its value to the last bits.
    stuck = np.flatnonzero(phases == 0)
    runs = np.split(stuck, np.flatnonzero(np.diff(stuck) != 1) + 1)
    rate = np.max(np.abs(expected[:, 1]))
    for r in runs:
        if len(r) > 1:
            assert np.max(np.abs(got[r, 1])) <= 1e-15 * rate
            assert np.ptp(got[r, 0]) <= 1e-14 * max(np.max(np.abs(got[r, 0])), 1e-3)


def test_below_the_friction_the_hub_never_moves(fmu_path):
    got = run(fmu_path, Params(n_modes=4), 0.01, np.full(300, 0.0099))
    assert np.all(got[:, :4] == 0.0)
    # The root moment is the beam's: nothing reaches it.
    assert np.all(got[:, 4] == 0.0)


def test_zero_friction_is_the_frictionless_fmu_bit_for_bit(fmu_path):
    p = Params(n_modes=6, tip_mass=0.1, hub_inertia=0.5)
    a = simulate_fmu(fmu_path, start_values={**p.start_values(), "tau_in": 0.1}, stop_time=1.0,
                     output_interval=STEP, output=OUTPUTS)
    b = simulate_fmu(fmu_path, start_values={**p.start_values(), "tau_in": 0.1, "hub_friction": 0.0},
                     stop_time=1.0, output_interval=STEP, output=OUTPUTS)
    for name in OUTPUTS:
        assert np.array_equal(a[name], b[name]), name


def test_what_is_not_served_yet_is_refused_by_name(fmu_path, capfd):
    for start in ({"hub_friction": 0.01, "stiffening": True, "hub_inertia": 0.5},
                  {"hub_friction": -0.01}):
        with pytest.raises(Exception):
            simulate_fmu(fmu_path, start_values=start, stop_time=0.1, output_interval=STEP)
    out = capfd.readouterr().out
    assert "hub_friction = 0.01 > 0 is served with the linear model only" in out
    assert "parameter hub_friction = -0.01 is out of range" in out


def test_model_exchange_finds_the_same_stops_and_breakaways_with_cvode(fmu_path):
    # The direct drive's case: a push, then the beam's ringing alone makes
    # the hub slip and stick again and again. Model Exchange's event
    # indicator stick_slip and its discrete phase, with fmpy's CVode at
    # 1e-10, against the exact Co-Simulation.
    p, friction, _ = CASES[1]
    signal = np.array([(0.0, 0.05), (0.5, 0.05), (0.5, 0.0), (2.5, 0.0)],
                      dtype=[("time", float), ("tau_in", float)])
    start = {**p.start_values(), "hub_friction": friction}
    cs = simulate_fmu(fmu_path, start_values=start, input=signal, stop_time=2.5, output_interval=STEP,
                      output=OUTPUTS)
    me = simulate_fmu(fmu_path, fmi_type="ModelExchange", start_values=start, input=signal, stop_time=2.5,
                      output_interval=STEP, output=OUTPUTS + ["stick_slip"], relative_tolerance=1e-10)
    # fmpy adds a row at each event: the grid's rows, the last at each time.
    rows = np.array([np.flatnonzero(np.abs(me["time"] - t) < 1e-9)[-1] for t in cs["time"]])
    assert len(me) > len(cs) + 10, "events were found"
    # The input's own step at 0.5 s: the two interfaces read it on either side.
    keep = np.abs(cs["time"] - 0.5) > 1e-9
    for name in OUTPUTS:
        peak = np.max(np.abs(cs[name]))
        err = np.max(np.abs(me[name][rows][keep] - cs[name][keep]))
        # CVode's tolerance: 1.6e-7 of the peak is reached (the hub's rate).
        assert err <= 1e-6 * peak, f"{name}: {err:.3e} of {peak:.3e}"
    # Held, the hub's rate is 0 in both (43 of the grid's samples here); the
    # indicator stays positive between events.
    stuck = np.abs(cs["theta_dot"]) < 1e-15
    assert np.count_nonzero(stuck) > 40 and np.all(np.abs(me["theta_dot"][rows][stuck]) < 1e-15)
    assert np.all(me["stick_slip"][rows] >= -1e-6)


def test_fmu_states_continue_bit_identically_through_stick_and_slip(fmu_path):
    p, friction, profile = CASES[1]
    unit = Unit(fmu_path, "friction-state", {**p.start_values(), "hub_friction": friction})
    vrs = [unit.vr(o) for o in OUTPUTS]
    tau = unit.vr("tau_in")
    fmu = unit.fmu

    def advance(k0, k1):
        rows = []
        for k in range(k0, k1):
            fmu.setReal([tau], [0.05 if k * STEP < 0.5 else 0.0])
            fmu.doStep(k * STEP, STEP)
            rows.append(fmu.getReal(vrs))
        return rows

    try:
        advance(0, 300)
        state = fmu.getFMUstate()
        serialized = fmu.serializeFMUstate(state)
        first = advance(300, 700)
        fmu.setFMUstate(state)
        again = advance(300, 700)
        fmu.setFMUstate(fmu.deSerializeFMUstate(serialized))
        restored = advance(300, 700)
        assert first == again == restored
        # The stretch holds stick and slip both (the hub's rate is 0 and not).
        rates = np.array(first)[:, 1]
        assert np.any(np.abs(rates) < 1e-15) and np.any(np.abs(rates) > 1e-3)
        fmu.freeFMUstate(state)
    finally:
        unit.free()
