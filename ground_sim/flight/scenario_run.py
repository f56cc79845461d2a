"""
Fly a scenario offline: its aircraft, airport, runway, wind, pilot and events through the one
closed-loop harness (:func:`ground_sim.flight.harness.fly`).

:func:`run_scenario` builds the aircraft with the scenario's overrides, the simulator on the
scenario's runway and airport, the pilot profile with the scenario's technique, the pitch
law with the scenario's switches and gains, and the :class:`ground_sim.flight.environment.
Environment`; it returns the events and the summary of ``ground-sim up --json`` plus the
scenario figures (``max_lateral_deviation_m``, ``stop_x_m``, ``runway_remaining_m``,
``max_sideslip_deg``, ``wind_at_liftoff_mps``) and the environment's record (events fired,
wind).
"""

from dataclasses import dataclass
from dataclasses import field
from dataclasses import replace
import math

import numpy as np

from ground_sim.fcs.control_laws import load_pitch_law_config
from ground_sim.flight.environment import Environment
from ground_sim.flight.environment import pack_options
from ground_sim.flight.environment import scenario_aircraft
from ground_sim.flight.harness import fly
from ground_sim.flight.scenario import load_scenario
from ground_sim.flight.start import rest_simulator
from ground_sim.pilots.profile import load_profile
from ground_sim.state import Y
from ground_sim.units import DEG
from ground_sim.units import KT

BETA_MIN_SPEED = 30.0    # [m/s] sideslip counted above this airspeed (meaningless below)
SIM_HALF_WIDTH = 200.0   # [m] lateral offset at which the simulation itself stops


@dataclass
class ScenarioResult:
    """
    A scenario flown offline.

    Attributes
    ----------
    scenario : Scenario
    events : dict
        Takeoff events ``{'t_s', 'x_m', 'v_true_mps', 'v_cal_kt'}`` by name.
    summary : dict
        ``ground-sim up --json``'s summary plus the scenario figures (SI, deg and kt where
        named so).
    fired : dict
        The scenario's events that fired: name -> ``{'t_trigger_s', 't_action_s'}``.
    history : dict
        The harness's time histories (channel -> array).
    reason : str
        Why the flight ended.

    """

    scenario: object
    events: dict
    summary: dict
    fired: dict
    history: dict = field(repr=False)
    reason: str = ''


class _RecordingEnvironment(Environment):
    """An :class:`Environment` that also keeps the wind and the largest sideslip."""

    def reset(self, sim=None):
        """Reset, and forget the record."""
        self.wind_log = []
        self.max_abs_beta = 0.0
        super().reset(sim)

    def update(self, sim):
        """Update, and record (t, wind) and |beta| above :data:`BETA_MIN_SPEED`."""
        super().update(sim)
        y = sim.y_view
        self.wind_log.append((sim.t,) + tuple(self.wind))
        if y[Y.V_TRUE] > BETA_MIN_SPEED:
            self.max_abs_beta = max(self.max_abs_beta, abs(y[Y.BETA]))


def scenario_profile(sc):
    """
    The scenario's pilot profile with its technique (rotation rate, target, delay) and its
    lateral technique (``none``: no wheel and pedals).
    """
    prof = load_profile(sc.pilot.profile)
    rot = prof.rotate
    if sc.pilot.rotation_rate_deg_s is not None:
        rot = replace(rot, rate_deg_s=sc.pilot.rotation_rate_deg_s)
    if sc.pilot.target_pitch_deg is not None:
        rot = replace(rot, target_pitch_deg=sc.pilot.target_pitch_deg)
    if sc.pilot.rotation_delay_s is not None:
        rot = replace(rot, delay_s=sc.pilot.rotation_delay_s)
    prof = replace(prof, rotate=rot)
    if sc.pilot.lateral == 'none':
        prof = replace(prof, lateral=replace(prof.lateral, enabled=False))
    return prof


def scenario_simulator(scenario, aircraft=None, dt=1e-3, substeps=1, recording=False):
    """
    The simulator and the environment of a scenario, ready to fly (at rest).

    Parameters
    ----------
    scenario : Scenario
    aircraft : Aircraft, optional
        Replaces the scenario's aircraft file (the overrides still apply).
    dt : float
        Physics step [s].
    substeps : int
        RK4 sub-steps per physics step.
    recording : bool
        The environment also keeps its wind and the largest sideslip (offline runs).

    Returns
    -------
    (Simulator, Environment)
        The simulator stops far off the side of the runway (:data:`SIM_HALF_WIDTH`); the
        runway exit is the detector's event.

    """
    ac = scenario_aircraft(scenario, aircraft)
    sim = rest_simulator(ac, dt=dt, substeps=substeps, runway_half_width=SIM_HALF_WIDTH,
                         **pack_options(scenario))
    env = (_RecordingEnvironment if recording else Environment)(scenario, ac.geometry.b)
    return sim, env


def run_scenario(scenario, aircraft=None, dt=1e-3):
    """
    Fly a scenario offline and return a :class:`ScenarioResult`.

    Parameters
    ----------
    scenario : Scenario or str
        A scenario or its name/path (:func:`ground_sim.flight.scenario.load_scenario`).
    aircraft : Aircraft, optional
        Replaces the scenario's aircraft file (the overrides still apply).
    dt : float
        Physics step [s].

    """
    sc = load_scenario(scenario) if isinstance(scenario, str) else scenario
    sim, env = scenario_simulator(sc, aircraft, dt=dt, recording=True)
    ac = sim.aircraft
    profile = scenario_profile(sc)
    law = load_pitch_law_config(sc.control_law.gains or None, aircraft=ac)
    law = replace(law, sas_enabled=sc.control_law.sas,
                  protection_enabled=sc.control_law.protection)
    v_r = None
    if sc.pilot.rotation_speed_offset_kt:
        from ground_sim.pilots.scripted import profile_rotation_speed
        v_r = profile_rotation_speed(profile, ac) + sc.pilot.rotation_speed_offset_kt * KT
        profile = replace(profile, v_r_kt=v_r / KT)
    res = fly(profile, sim=sim, law_config=law, environment=env, t_max=sc.duration_s,
              stop_on=('stop', 'runway_exit'), runway_length=sc.runway.length_m,
              runway_half_width=sc.runway.half_width_m)
    summary = dict(res.flight_summary)
    summary.update(scenario_figures(sc, res.events, summary, env))
    return ScenarioResult(sc, dict(res.events), summary, dict(env.fired), res.history,
                          res.reason)


def scenario_figures(sc, events, summary, env):
    """The scenario's own summary figures (SI; deg where named so)."""
    out = {'scenario': sc.name,
           'max_lateral_deviation_m': summary['max_abs_lateral_offset_m'],
           'max_sideslip_deg': env.max_abs_beta / DEG,
           'runway_length_m': sc.runway.length_m,
           'runway_surface': sc.runway.surface}
    end = None
    for name in ('stop', 'screen_35ft', 'main_gear_liftoff'):
        if name in events:
            end = events[name]['x_m']
            break
    out['runway_remaining_m'] = None if end is None else sc.runway.length_m - end
    if 'stop' in events:
        out['stop_x_m'] = events['stop']['x_m']
    out['wind_at_liftoff_mps'] = None
    if 'main_gear_liftoff' in events and env.wind_log:
        log = np.array(env.wind_log)
        i = min(int(np.searchsorted(log[:, 0], events['main_gear_liftoff']['t_s'])),
                len(log) - 1)
        out['wind_at_liftoff_mps'] = float(math.sqrt(float(np.sum(log[i, 1:] ** 2))))
    return out
