"""Pitch law and tail-strike protection: unit behaviour and nonlinear closed-loop takeoffs."""

from dataclasses import replace
import math

import numpy as np
import pytest

from ground_sim.aircraft import load_aircraft
from ground_sim.aircraft import with_cg_shift
from ground_sim.fcs.control_laws import LawInputs
from ground_sim.fcs.control_laws import load_pitch_law_config
from ground_sim.fcs.control_laws import PitchLaw
from ground_sim.fcs.control_laws import PitchLawConfig
from ground_sim.fcs.control_laws import TailGeometry
from ground_sim.flight.harness import run_takeoff
from ground_sim.linear.trim import takeoff_stabilizer
from ground_sim.units import DEG

AC = load_aircraft()
CFG = load_pitch_law_config()


def test_yaml_equals_dataclass_defaults():
    assert CFG == PitchLawConfig()


def test_strike_attitude_matches_fctm_geometry():
    g = TailGeometry.from_aircraft(AC)
    # aircraft_data 3.10: 11.0 deg with struts and tires extended, ~9.2 deg at static
    assert g.strike_attitude(0.0) / DEG == pytest.approx(11.0, abs=0.05)
    assert g.strike_attitude(0.295, 0.085) / DEG == pytest.approx(9.2, abs=0.1)
    # the static tire deflection comes from the static load per main gear (aircraft_data 3.5)
    assert g.tire_deflection(358.9e3) == pytest.approx(0.085, abs=0.001)
    # height adds clearance: the limit grows once airborne
    assert g.strike_attitude(0.0, 0.0, 1.0) > g.strike_attitude(0.0)


def test_mode_logic_debounce_and_integrator_frozen_on_ground():
    law = PitchLaw(CFG, TailGeometry.from_aircraft(AC))
    on_ground = LawInputs(stick=0.5, q=0.0, wow_nose=True, wow_main=True)
    for _ in range(50):
        out = law.step(on_ground)
    assert out.mode == 'ground' and out.integrator == 0.0
    rot = replace(on_ground, wow_nose=False)
    modes = [law.step(rot).mode for _ in range(12)]
    n_debounce = round(CFG.wow_debounce * CFG.rate_hz)
    assert modes[n_debounce - 2] == 'ground' and modes[n_debounce] == 'rotation'
    # one-sample glitch of weight on wheels does not change the mode
    law.step(replace(rot, wow_main=False))
    assert law.step(rot).mode == 'rotation'


def test_anti_windup_stops_integrating_at_the_elevator_limit():
    law = PitchLaw(CFG, TailGeometry.from_aircraft(AC))
    rot = dict(theta=0.0, wow_nose=False, wow_main=True, h_gear=0.0)
    # unsaturated: a small steady rate error integrates linearly
    small = LawInputs(stick=0.1, q=0.0, **rot)
    outs = [law.step(small) for _ in range(100)]
    assert not outs[-1].saturated and outs[-1].mode == 'rotation'
    i0 = outs[-1].integrator
    assert i0 > 0.0
    assert law.step(small).integrator - i0 == pytest.approx(0.1 * CFG.q_max / CFG.rate_hz)
    # saturated nose-up with an error asking for more nose-up: the integrator is frozen
    big = LawInputs(stick=1.0, q=-0.5, **rot)
    outs = [law.step(big) for _ in range(200)]
    assert outs[-1].saturated and outs[-1].elevator == CFG.elevator_min
    assert outs[-1].integrator == pytest.approx(outs[0].integrator)
    # an error of the other sign, out of saturation, unwinds it at once
    back = law.step(LawInputs(stick=0.0, q=0.05, **rot))
    assert not back.saturated
    assert back.integrator == pytest.approx(outs[-1].integrator - 0.05 / CFG.rate_hz)


def test_protection_limits_rate_demand_near_the_limit():
    law = PitchLaw(CFG, TailGeometry.from_aircraft(AC))
    lim = TailGeometry.from_aircraft(AC).strike_attitude(0.2) - CFG.margin
    out = law.step(LawInputs(stick=1.0, theta=lim - 0.01, wow_nose=False, main_stroke=0.2))
    assert out.protection_active
    assert out.q_cmd == pytest.approx(0.01 / CFG.t_anticipation)
    off = PitchLaw(replace(CFG, protection_enabled=False), TailGeometry.from_aircraft(AC))
    out = off.step(LawInputs(stick=1.0, theta=lim - 0.01, wow_nose=False, main_stroke=0.2))
    assert not out.protection_active and out.q_cmd == pytest.approx(CFG.q_max)


def test_nan_stick_gives_neutral_demand():
    law = PitchLaw(CFG, TailGeometry.from_aircraft(AC))
    out = law.step(LawInputs(stick=math.nan))
    assert out.q_cmd_pilot == 0.0 and math.isfinite(out.elevator)


@pytest.mark.parametrize('field', ['q', 'theta', 'main_stroke', 'h_gear'])
def test_nan_measurement_holds_the_last_command(field):
    law = PitchLaw(CFG, TailGeometry.from_aircraft(AC))
    good = LawInputs(stick=0.3, q=0.01, theta=0.05, wow_nose=False, wow_main=True)
    for _ in range(30):
        last = law.step(good)
    bad = law.step(replace(good, **{field: math.nan}))
    assert bad == last and math.isfinite(bad.elevator)
    assert law.integrator == last.integrator
    # before any good sample: the trim elevator, finite
    fresh = PitchLaw(CFG, TailGeometry.from_aircraft(AC))
    assert fresh.step(replace(good, **{field: math.inf})).elevator == CFG.elevator_trim


def test_protection_also_acts_with_the_sas_off():
    geo = TailGeometry.from_aircraft(AC)
    lim = geo.strike_attitude(0.2) - CFG.margin
    inp = LawInputs(stick=1.0, theta=lim + 0.02, wow_nose=False, main_stroke=0.2)
    direct = PitchLaw(replace(CFG, sas_enabled=False), geo).step(inp)
    assert direct.protection_active and direct.q_cmd < 0.0
    assert direct.elevator > 0.0            # nose down past the limit, despite full aft stick
    bare = PitchLaw(replace(CFG, sas_enabled=False, protection_enabled=False), geo).step(inp)
    assert bare.elevator == pytest.approx(max(-(CFG.k_ff + CFG.k_q) * CFG.q_max,
                                              CFG.elevator_min))


def _fly(ac, full_aft, protection=True):
    law = PitchLaw(replace(CFG, protection_enabled=protection), TailGeometry.from_aircraft(ac))
    return run_takeoff(ac, law=law, full_aft=full_aft, t_max=70.0)


def _fwd_cg():
    """Forward CG (12 % MAC) at MTOW with its own take-off stabilizer setting."""
    fwd = with_cg_shift(AC, 0.21 * AC.geometry.cbar)
    return with_cg_shift(AC, 0.21 * AC.geometry.cbar, stabilizer=takeoff_stabilizer(fwd))


ENVELOPE = {'aft_cg_mtow': AC, 'fwd_cg_mtow': _fwd_cg()}
# measured (run_takeoff, 1 ms steps): normal rotation lift-off after V_R [s] and max pitch
# [deg] (target 8 deg); abusive rotation with protection: min tail clearance [m]
MEASURED = {'aft_cg_mtow': {'liftoff_after_v_r_s': 3.580, 'max_pitch_deg': 7.900,
                            'min_tail_clearance_m': 0.3604},
            'fwd_cg_mtow': {'liftoff_after_v_r_s': 3.564, 'max_pitch_deg': 8.267,
                            'min_tail_clearance_m': 0.3097}}


@pytest.mark.parametrize('name', sorted(ENVELOPE))
def test_normal_rotation_with_the_law(name):
    r = _fly(ENVELOPE[name], full_aft=False)
    s = r.summary
    m = MEASURED[name]
    # doc/model.md: lift-off 3.6 s after V_R (measured 3.580 / 3.564 s); FCTM range 3-4 s
    assert s['liftoff_after_v_r_s'] == pytest.approx(m['liftoff_after_v_r_s'], abs=0.05)
    # doc/model.md: at most 0.3 deg overshoot of the 8 deg target (measured -0.10 / +0.27 deg)
    assert s['max_pitch_deg'] == pytest.approx(m['max_pitch_deg'], abs=0.03)
    assert s['max_pitch_deg'] <= 8.0 + 0.3
    assert not s['protection_was_active'] and not s['tail_strike']


@pytest.mark.slow
@pytest.mark.parametrize('name', sorted(ENVELOPE))
def test_abusive_rotation_protection_prevents_tail_strike(name):
    ac = ENVELOPE[name]
    prot = _fly(ac, full_aft=True)
    h = prot.history
    assert not prot.summary['tail_strike']
    # doc/model.md: 0.31-0.36 m of clearance with the protection (measured 0.3604 / 0.3097 m)
    assert prot.summary['min_tail_clearance_m'] == pytest.approx(
        MEASURED[name]['min_tail_clearance_m'], abs=0.01)
    assert prot.summary['protection_was_active']
    active = h['h_gear'] < CFG.protection_off_height
    # pitch stays below the protection's limit while it is engaged: measured at least
    # 0.72 deg (aft) / 0.47 deg (fwd) below it
    assert np.all(h['theta'][active] <= h['theta_limit'][active] - 0.2 * DEG)
    bare = _fly(ac, full_aft=True, protection=False)
    assert bare.summary['tail_strike'], bare.summary
    # without it the tail skid is pressed into the runway: measured -0.015 / -0.017 m
    assert bare.summary['min_tail_clearance_m'] < -0.005
