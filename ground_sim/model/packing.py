"""
Pack an :class:`~ground_sim.aircraft.Aircraft` into the float arrays the compiled physics reads.

Run-time options that are not aircraft data (wind, field elevation, switches used by the
physics tests to turn force groups off) are arguments of :func:`pack`.

Optional blocks of the aircraft file: without ``landing_gear`` the gear and tail contact are
switched off (``GEAR_ON = 0``) and the strut rows and tail point are zeros at the CG, so the
wheel height and tail clearance read the CG height; without ``ground_effect`` the tables
give K = 0 at every height (no dCL, dCm increment).
"""

from dataclasses import dataclass
import math

import numpy as np

from ground_sim.model import layout as ly
from ground_sim.units import G0
from ground_sim.units import INCH
from ground_sim.units import KT
from ground_sim.units import PSI

#: tire data not yet in the aircraft file (doc/aircraft_data.md 11.1, [T]/[U]):
#: inflation [Pa] and width [m] of (nose, left main, right main)
TIRE_PRESSURE = (185.0 * PSI, 205.0 * PSI, 205.0 * PSI)
TIRE_WIDTH = (7.75 * INCH, 16.5 * INCH, 16.5 * INCH)
SPOOL_DOWN_TAU = 2.0      # [s] failed engine's thrust decay (JSBSim turbine, AD 11.3 [S])
WINDMILL_CD = 0.0024      # [-] on S, one windmilling CFM56-7 nacelle (AD 11.3 [T])
ANTISKID_EFFICIENCY = 0.80   # [-] fully modulating antiskid, 25.109(c)(2)
#: ground speeds [m/s] between which the pedals' nose-wheel steering fades out ([E]: a
#: fly-by-wire law that hands the yaw to the rudder as it becomes effective, full up to
#: 40 kt, none from 130 kt; the tiller is not modelled)
STEERING_FADE = (40.0 * KT, 130.0 * KT)


#: tables of an aircraft without ground-effect data: K(h/b) = 0 everywhere
_NO_GROUND_EFFECT = ((0.0, 1.0), (0.0, 0.0), (0.0, 1.0), (0.0, 0.0), (0.0, 0.0))


@dataclass(frozen=True)
class _Off:
    """Placeholder friction and tail values of an aircraft without gear (never used: gear off)."""

    mu_roll: float = 0.0
    mu_breakout: float = 0.0
    v_breakout: float = 1.0
    mu_brake_max: float = 0.0
    mu_side_max: float = 0.0
    v_stiction: float = 1.0
    v_slip0: float = 1.0
    contact: tuple = (0.0, 0.0, 0.0)
    k: float = 0.0
    c: float = 0.0
    mu: float = 0.0


_NO_FRICTION = _NO_TAIL = _Off()


@dataclass(frozen=True)
class ModelData:
    """Packed parameters: ``P`` (N_P,), ``G`` (3, N_G) and the five ground-effect tables."""

    P: np.ndarray
    G: np.ndarray
    tables: tuple

    @property
    def args(self):
        """Arguments after (xs, u) of the compiled functions: (P, G, *tables)."""
        return (self.P, self.G) + self.tables


def static_gear_shares(ac):
    """
    Share [-] of the weight on (nose, left main, right main) from the statics of the geometry.

    Level attitude, moments about the CG of vertical reactions only.

    """
    if ac.landing_gear is None:
        raise ValueError(f'aircraft {ac.name!r} has no landing_gear block: no gear shares')
    xn = ac.landing_gear.nose.contact_static[0]
    xm = 0.5 * (ac.landing_gear.left_main.contact_static[0]
                + ac.landing_gear.right_main.contact_static[0])
    nose = -xm / (xn - xm)
    return np.array([nose, 0.5 * (1.0 - nose), 0.5 * (1.0 - nose)])


def pack(ac, wind_ned=(0.0, 0.0, 0.0), field_elevation=0.0, aero=True, gear=True,
         thrust=True, gravity=G0, tire_pressure=TIRE_PRESSURE, tire_width=TIRE_WIDTH,
         spool_down_tau=SPOOL_DOWN_TAU, windmill_cd=WINDMILL_CD, isa_deviation=0.0,
         steering_fade=STEERING_FADE):
    """
    Return :class:`ModelData` for aircraft ``ac``.

    Parameters
    ----------
    ac : Aircraft
    wind_ned : sequence of 3 float
        Constant wind velocity in NED [m/s] (the air moves with this velocity).
    field_elevation : float
        Runway (pressure) altitude for the ISA [m].
    isa_deviation : float
        Temperature above ISA at that pressure [K] (density and speed of sound follow).
    steering_fade : (float, float)
        Ground speeds [m/s] from which the pedals' nose-wheel steering fades, and at which
        it is gone (equal: no fade).
    aero, gear, thrust : bool
        Switch force groups off (physics tests: free body, free fall).
    gravity : float
        Gravitational acceleration [m/s^2].
    tire_pressure, tire_width : sequence of 3 float
        Inflation [Pa] and width [m] of the (nose, left main, right main) tires (wet friction,
        hydroplaning, contaminant drag).
    spool_down_tau : float
        Time constant [s] of a failed engine's thrust decay.
    windmill_cd : float
        Drag coefficient [-] on S of one failed (windmilling) engine.

    The run-time environment (gust rates, runway slope and surface, engine failures, ground
    spoilers) starts calm, level, dry, healthy and stowed; :class:`ground_sim.sim.Simulator`
    sets it.

    """
    P = np.zeros(ly.N_P)
    a = ac.aero
    geo = ac.geometry
    act = ac.actuators
    eng = ac.engines
    has_gear = ac.landing_gear is not None
    fr = ac.landing_gear.friction if has_gear else _NO_FRICTION
    tail = ac.landing_gear.tail if has_gear else _NO_TAIL
    values = {
        'MASS': ac.mass, 'IXX': ac.inertia.Ixx, 'IYY': ac.inertia.Iyy, 'IZZ': ac.inertia.Izz,
        'IXZ': ac.inertia.Ixz, 'S': geo.S, 'B': geo.b, 'CBAR': geo.cbar,
        'XREF': geo.aero_ref_offset_x,
        'CL0': a.CL0, 'CLA': a.CLalpha, 'CLAD': a.CLalphadot, 'CLQ': a.CLq, 'CLDE': a.CLde,
        'CLIH': a.CLih, 'CLMAX': a.CLmax, 'CM0': a.Cm0, 'CMA': a.Cmalpha,
        'CMAD': a.Cmalphadot, 'CMQ': a.Cmq, 'CMDE': a.Cmde, 'CMIH': a.Cmih, 'CD0': a.CD0,
        'KIND': a.k_induced, 'CDDE': a.CDde, 'CYB': a.CYbeta, 'CYDR': a.CYdr,
        'CLB': a.Clbeta, 'CLP': a.Clp, 'CLR': a.Clr, 'CLDA': a.Clda, 'CLDR': a.Cldr,
        'CNB': a.Cnbeta, 'CNP': a.Cnp, 'CNR': a.Cnr, 'CNDA': a.Cnda, 'CNDR': a.Cndr,
        'T0': eng.T0_each, 'BPR': eng.bpr, 'TAU_ENG': eng.tau, 'IDLE': eng.idle_fraction,
        'ENG_L_X': eng.position_left[0], 'ENG_L_Y': eng.position_left[1],
        'ENG_L_Z': eng.position_left[2], 'ENG_R_X': eng.position_right[0],
        'ENG_R_Y': eng.position_right[1], 'ENG_R_Z': eng.position_right[2],
        'TAU_E': act.tau_elevator, 'TAU_IH': act.tau_stabilizer, 'TAU_A': act.tau_aileron,
        'TAU_R': act.tau_rudder, 'RATE_E': act.rate_elevator, 'RATE_IH': act.rate_stabilizer,
        'RATE_A': act.rate_aileron, 'RATE_R': act.rate_rudder,
        'E_LO': act.elevator_limits[0], 'E_HI': act.elevator_limits[1],
        'IH_LO': act.stabilizer_limits[0], 'IH_HI': act.stabilizer_limits[1],
        'A_LO': act.aileron_limits[0], 'A_HI': act.aileron_limits[1],
        'R_LO': act.rudder_limits[0], 'R_HI': act.rudder_limits[1],
        'MU_ROLL': fr.mu_roll, 'MU_BO': fr.mu_breakout, 'V_BO': fr.v_breakout,
        'MU_BRAKE': fr.mu_brake_max, 'MU_SIDE': fr.mu_side_max, 'V_STIC': fr.v_stiction,
        'V_SLIP0': fr.v_slip0,
        'TAIL_X': tail.contact[0], 'TAIL_Y': tail.contact[1], 'TAIL_Z': tail.contact[2],
        'TAIL_K': tail.k, 'TAIL_C': tail.c, 'TAIL_MU': tail.mu,
        'WIND_N': wind_ned[0], 'WIND_E': wind_ned[1], 'WIND_D': wind_ned[2],
        'GRAV': gravity, 'H_FIELD': field_elevation,
        'AERO_ON': float(aero), 'GEAR_ON': float(gear and has_gear), 'THRUST_ON': float(thrust),
        'GUST_P': 0.0, 'GUST_Q': 0.0, 'GUST_R': 0.0, 'SLOPE': 0.0, 'SURFACE': 0.0, 'DEPTH': 0.0,
        'ANTISKID': ANTISKID_EFFICIENCY, 'FAIL_R': 0.0, 'FAIL_L': 0.0,
        'TAU_SPOOL': spool_down_tau, 'WINDMILL_CD': windmill_cd, 'DT_ISA': isa_deviation,
        'STEER_V0': steering_fade[0], 'STEER_V1': steering_fade[1],
        'SPOILER': 0.0, 'SPL_LIFT': 1.0 if ac.spoilers is None else ac.spoilers.lift_factor,
        'SPL_DCD': 0.0 if ac.spoilers is None else ac.spoilers.delta_CD,
    }
    for name, value in values.items():
        P[getattr(ly, 'P_' + name)] = float(value)
    missing = [n for n in dir(ly) if n.startswith('P_') and n[2:] not in values]
    assert not missing, missing

    G = np.zeros((3, ly.N_G))
    shares = static_gear_shares(ac) if has_gear else ()
    for i, st in enumerate(ac.struts):
        o = st.oleo
        t = st.tire
        kt = t.k * st.n_tires
        row = G[i]
        row[ly.G_X], row[ly.G_Y] = st.contact_static[0], st.contact_static[1]
        row[ly.G_Z0] = st.axle_at_full_extension_z
        row[ly.G_R0] = t.R0
        row[ly.G_KT] = kt
        row[ly.G_CT] = 2.0 * t.zeta * math.sqrt(kt * shares[i] * ac.mass)
        row[ly.G_AA] = o.A_a
        row[ly.G_PA0] = o.p_a0
        row[ly.G_V0] = o.V0
        row[ly.G_NPOLY] = o.n_static
        row[ly.G_KH_C] = o.rho_oil * o.A_h ** 3 / (2.0 * o.Cd ** 2 * o.A_n ** 2)
        row[ly.G_KH_R] = o.rho_oil * o.A_h ** 3 / (2.0 * o.Cd ** 2 * o.A_n_rebound ** 2)
        row[ly.G_SMAX] = o.s_max
        row[ly.G_MUSEAL] = o.mu_seal
        row[ly.G_CLIN] = o.c_lin
        row[ly.G_BRAKE] = {'none': -1.0, 'left': 0.0, 'right': 1.0}[st.brake]
        row[ly.G_STEER] = st.steer_limit
        row[ly.G_CORN] = t.cornering_per_deg * 180.0 / math.pi
        row[ly.G_TIRE_P] = tire_pressure[i]
        row[ly.G_TIRE_W] = tire_width[i]
        row[ly.G_NTIRE] = st.n_tires
    ge = ac.ground_effect
    raw = _NO_GROUND_EFFECT if ge is None else (ge.K_hb, ge.K_val, ge.alpha_tab, ge.dCL, ge.dCm)
    tables = tuple(np.asarray(v, dtype=float) for v in raw)
    return ModelData(P=P, G=G, tables=tables)
