"""
On-ground pitch control laws: pitch-rate command with SAS and tail-strike protection.

Pure Python, discrete time at the control rate. Conventions: stick in [-1, 1], aft (pull)
positive; elevator positive trailing edge down (nose down), so a nose-up demand gives a
negative elevator.

Structure (one law from brake release to the first seconds of flight):

- the stick commands a pitch rate q_cmd = stick * q_max [rad/s];
- elevator = -(k_ff q_cmd + k_q (q_cmd - q) + k_i integral(q_cmd - q)) + elevator_trim, limited
  to the actuator range; the integrator runs only once the nose wheel is off the runway
  (on three wheels q cannot follow and would wind up) and stops integrating into a limit
  (anti-windup by conditional integration);
- tail-strike protection limits the commanded rate so that the attitude predicted one
  anticipation time ahead stays below the tail-strike attitude minus a margin:
  q_cmd <= (theta_limit - theta) / t_anticipation. theta_limit comes from the geometry: the
  attitude at which the aft body touches while rotating about the main-gear contact at the
  current strokes and tire deflections, plus the angle the current wheel height adds, minus
  ``margin``; the
  protection is active on the ground and until ``protection_off_height`` after lift-off.
- modes from weight on wheels with a debounce time: ``ground`` (nose wheel loaded),
  ``rotation`` (mains only), ``flight`` (no wheel loaded).
"""

from dataclasses import dataclass
from dataclasses import replace
import math

from ground_sim.schema import build
from ground_sim.schema import load_yaml
from ground_sim.schema import SchemaError
from ground_sim.schema import spec
from ground_sim.schema import validate

MODES = ('ground', 'rotation', 'flight')

#: fields of PitchLawConfig that come from the aircraft file, not from config/control_laws.yaml
FROM_AIRCRAFT = {'elevator_min': 0, 'elevator_max': 1}   # index in actuators.elevator_limits


class PitchLawConfigError(SchemaError):
    """A pitch-law gains file with unknown keys or invalid values (all listed, key paths)."""


@dataclass(frozen=True)
class PitchLawConfig:
    """
    Gains and limits of the pitch law (``config/control_laws.yaml``), SI and rad.

    ``elevator_min`` and ``elevator_max`` are the aircraft's ``actuators.elevator_limits``
    (the one source of the elevator limits): :func:`load_pitch_law_config` sets them from
    the aircraft; the defaults here are those of the default aircraft.

    """

    rate_hz: float = spec(100.0, 'Hz', 1.0, 10000.0, 'control rate')
    q_max: float = spec(0.1745, 'rad/s', 0.0, 2.0, 'pitch-rate demand at full aft stick')
    k_ff: float = spec(1.2, 's', 0.0, 100.0, 'elevator feed-forward per rad/s of demand')
    k_q: float = spec(3.5, 's', 0.0, 100.0, 'elevator per rad/s of pitch-rate error')
    k_i: float = spec(0.75, '1', 0.0, 100.0, 'elevator per rad of integrated rate error')
    elevator_trim: float = spec(0.0, 'rad', -1.0, 1.0, 'elevator bias')
    elevator_min: float = spec(-0.4363, 'rad', -1.5, 0.0,
                               'lower elevator limit (from actuators.elevator_limits)')
    elevator_max: float = spec(0.3491, 'rad', 0.0, 1.5,
                               'upper elevator limit (from actuators.elevator_limits)')
    sas_enabled: bool = spec(True, doc='feedback on q (off: stick to elevator direct)')
    protection_enabled: bool = spec(True, doc='tail-strike protection')
    margin: float = spec(0.0175, 'rad', 0.0, 0.5, 'tail-strike margin')
    t_anticipation: float = spec(0.6, 's', 0.01, 10.0, 'prediction time of the protection')
    protection_off_height: float = spec(10.0, 'm', 0.0, 1000.0,
                                        'wheel height above which the protection is off')
    wow_debounce: float = spec(0.1, 's', 0.0, 10.0,
                               'time a weight-on-wheels change must persist')

    def __post_init__(self):
        """Check every field against its range."""
        validate(self, PitchLawConfigError)

    def consistency(self):
        """The trim lies within the elevator limits."""
        if not self.elevator_min <= self.elevator_trim <= self.elevator_max:
            yield ('elevator_trim', f'{self.elevator_trim} rad is outside the elevator limits '
                                    f'[{self.elevator_min}, {self.elevator_max}]')


def load_pitch_law_config(path=None, aircraft=None):
    """
    Load :class:`PitchLawConfig` from YAML (key ``pitch_law``), elevator limits from the aircraft.

    Parameters
    ----------
    path : str, optional
        Gains file; ``config/control_laws.yaml`` when None.
    aircraft : Aircraft, optional
        Gives ``elevator_min``, ``elevator_max`` [rad] (``actuators.elevator_limits``); the
        default aircraft when None. A gains file may repeat them (``design-sas`` writes
        them) only with the aircraft's values.

    Returns
    -------
    PitchLawConfig

    Raises
    ------
    PitchLawConfigError
        With the file name, listing every unknown key and invalid value (key paths
        ``pitch_law.k_q``).

    """
    if path is None:
        from ground_sim.aircraft import config_path
        path = config_path('control_laws.yaml')
    if aircraft is None:
        from ground_sim.aircraft import load_aircraft
        aircraft = load_aircraft()
    data = load_yaml(path, PitchLawConfigError) or {}
    section = data.get('pitch_law', {}) if isinstance(data, dict) else data
    limits = aircraft.actuators.elevator_limits
    problems = []
    if isinstance(section, dict):
        section = dict(section)
        for name, i in FROM_AIRCRAFT.items():
            if name in section:
                given = section.pop(name)
                if not (isinstance(given, (int, float)) and abs(given - limits[i]) <= 1e-9):
                    problems.append((f'pitch_law.{name}',
                                     f'{given!r} differs from actuators.elevator_limits[{i}] = '
                                     f'{limits[i]} rad of the aircraft, the one source of the '
                                     'elevator limits: leave the key out'))
    try:
        cfg = build(PitchLawConfig, section, 'pitch_law', PitchLawConfigError)
    except SchemaError as exc:
        problems.extend(exc.problems)
        cfg = None
    if not problems:
        try:
            return replace(cfg, elevator_min=limits[0], elevator_max=limits[1])
        except SchemaError as exc:
            problems.extend(('pitch_law.' + p, m) for p, m in exc.problems)
    raise PitchLawConfigError(problems=problems).prefixed(path)


@dataclass(frozen=True)
class TailGeometry:
    """Body-FRD geometry [m] for the tail-strike attitude: tail point and main-gear axle."""

    x_tail: float
    z_tail: float
    x_main: float
    z_axle_full_extension: float
    tire_radius: float
    tire_stiffness: float = math.inf   # [N/m] all tires of one main gear

    @classmethod
    def from_aircraft(cls, ac):
        """Take the geometry of the aircraft data (which needs its ``landing_gear`` block)."""
        from ground_sim.aircraft import require_block
        require_block(ac, 'landing_gear', 'the tail-strike geometry of the pitch law')
        m = ac.landing_gear.left_main
        t = ac.landing_gear.tail.contact
        return cls(t[0], t[2], m.contact_static[0], m.axle_at_full_extension_z, m.tire.R0,
                   m.tire.k * m.n_tires)

    def tire_deflection(self, load):
        """Main-gear tire deflection [m] under normal ``load`` [N] per gear."""
        return max(load, 0.0) / self.tire_stiffness

    def strike_attitude(self, stroke, tire_deflection=0.0, wheel_height=0.0):
        """
        Pitch attitude [rad] at which the tail touches the runway.

        Rotating about the main-gear contact at ``stroke`` [m] and tire deflection [m], with
        the wheels ``wheel_height`` [m] above the runway (0 on the ground).

        """
        z_contact = self.z_axle_full_extension - stroke + self.tire_radius - tire_deflection
        return math.atan2(z_contact - self.z_tail + wheel_height, self.x_main - self.x_tail)


@dataclass
class LawInputs:
    """What the law reads each period (SI, rad); built by :func:`law_inputs`."""

    stick: float = 0.0          # [-] pitch stick, aft positive, in [-1, 1]
    q: float = 0.0              # [rad/s] pitch rate
    theta: float = 0.0          # [rad] pitch attitude
    wow_nose: bool = True       # weight on the nose wheel
    wow_main: bool = True       # weight on either main gear
    main_stroke: float = 0.3    # [m] mean main-gear stroke
    main_load: float = 0.0      # [N] mean main-gear normal load (tire deflection)
    h_gear: float = 0.0         # [m] wheel height above the runway


#: weight-on-wheels threshold of the 0/1 ``wow_*`` flags of ``state.Y``: a flag above it means
#: the gear carries load. The kernel writes exactly 0 or 1; a recorded or transported flag
#: (float32, interpolated) counts as loaded only above one half.
WOW_THRESHOLD = 0.5


def law_inputs(stick, state, outputs):
    """
    Build the :class:`LawInputs` of one period from named state and outputs.

    The one place where the law's inputs are assembled: the FBW node's loop
    (:class:`ground_sim.fcs.fbw_loop.FbwLoop`) and therefore the offline harness
    (:mod:`ground_sim.flight.harness`) use it.

    Parameters
    ----------
    stick : float
        Pitch stick, aft positive [-1, 1].
    state : mapping
        ``state.STATE_NAMES`` name -> value; needs ``q`` [rad/s] and ``theta`` [rad].
    outputs : mapping
        ``state.OUTPUT_NAMES`` name -> value; needs ``wow_nose``, ``wow_left``,
        ``wow_right`` [0/1, loaded above :data:`WOW_THRESHOLD`], ``stroke_left``,
        ``stroke_right`` [m], ``h_gear`` [m], ``load_left``, ``load_right`` [N].

    Returns
    -------
    LawInputs
        ``wow_main`` when either main gear is loaded; ``main_stroke`` and ``main_load`` are
        the means of the two main gears [m, N].

    """
    return LawInputs(
        stick=stick, q=state['q'], theta=state['theta'],
        wow_nose=outputs['wow_nose'] > WOW_THRESHOLD,
        wow_main=outputs['wow_left'] > WOW_THRESHOLD or outputs['wow_right'] > WOW_THRESHOLD,
        main_stroke=0.5 * (outputs['stroke_left'] + outputs['stroke_right']),
        h_gear=outputs['h_gear'],
        main_load=0.5 * (outputs['load_left'] + outputs['load_right']))


@dataclass
class LawOutputs:
    """What the law commands and reports (every mode and limit is named)."""

    elevator: float
    q_cmd: float
    q_cmd_pilot: float
    mode: str
    theta_limit: float
    protection_active: bool
    integrator: float
    saturated: bool


class PitchLaw:
    """
    Discrete pitch law; call :meth:`step` once per control period.

    Parameters
    ----------
    config : PitchLawConfig
    geometry : TailGeometry

    """

    def __init__(self, config, geometry):
        self.config = config
        self.geometry = geometry
        self.dt = 1.0 / config.rate_hz
        self.reset()

    def reset(self):
        """Clear the integrator and the mode logic (start on the ground)."""
        self.integrator = 0.0
        self.mode = 'ground'
        self._last = None
        self._pending = None
        self._pending_time = 0.0

    def _update_mode(self, wow_nose, wow_main):
        raw = 'ground' if wow_nose else ('rotation' if wow_main else 'flight')
        if raw == self.mode:
            self._pending = None
            return
        if raw != self._pending:
            self._pending = raw
            self._pending_time = 0.0
        self._pending_time += self.dt
        if self._pending_time >= self.config.wow_debounce - 1e-12:
            self.mode = raw
            self._pending = None

    def step(self, inp):
        """
        Advance one period with :class:`LawInputs`; return :class:`LawOutputs`.

        A non-finite stick counts as neutral. A non-finite measurement (q, theta, stroke,
        height) holds the last output and leaves the integrator and mode untouched: the law
        never computes from bad data and never returns NaN.

        """
        c = self.config
        if not all(math.isfinite(v) for v in (inp.q, inp.theta, inp.main_stroke, inp.h_gear,
                                              inp.main_load)):
            if self._last is None:
                trim = min(max(c.elevator_trim, c.elevator_min), c.elevator_max)
                self._last = LawOutputs(trim, 0.0, 0.0, self.mode, math.nan, False,
                                        self.integrator, False)
            return self._last
        stick = inp.stick if math.isfinite(inp.stick) else 0.0
        stick = min(max(stick, -1.0), 1.0)
        self._update_mode(inp.wow_nose, inp.wow_main)
        q_pilot = stick * c.q_max
        geo = self.geometry
        theta_limit = geo.strike_attitude(inp.main_stroke, geo.tire_deflection(inp.main_load),
                                          max(inp.h_gear, 0.0)) - c.margin
        q_cmd = q_pilot
        protect = False
        if c.protection_enabled and inp.h_gear < c.protection_off_height:
            q_allowed = (theta_limit - inp.theta) / c.t_anticipation
            if q_cmd > q_allowed:
                q_cmd = q_allowed
                protect = True
        err = q_cmd - inp.q if c.sas_enabled else 0.0
        raw = -(c.k_ff * q_cmd + c.k_q * err + c.k_i * self.integrator) + c.elevator_trim
        if not c.sas_enabled:
            # no feedback: the (protection-limited) demand drives the elevator directly
            raw = -(c.k_ff + c.k_q) * q_cmd + c.elevator_trim
        elevator = min(max(raw, c.elevator_min), c.elevator_max)
        saturated = elevator != raw
        integrate = c.sas_enabled and self.mode != 'ground'
        # anti-windup: do not integrate further into a saturated elevator
        if integrate and not (saturated and (raw - elevator) * (-err) > 0.0):
            self.integrator += err * self.dt
        if self.mode == 'ground':
            self.integrator = 0.0
        self._last = LawOutputs(elevator, q_cmd, q_pilot, self.mode, theta_limit, protect,
                                self.integrator, saturated)
        return self._last
