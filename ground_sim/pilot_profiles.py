"""
Scripted pilots: a state machine that flies a takeoff profile from the simulator's outputs.

Pure Python, no ROS. ``ground_sim.nodes.scripted_pilot_node`` feeds it the named vectors of
``/ground_sim/state`` and ``/ground_sim/outputs`` and publishes what it returns on ``/joy``
(and, when the joystick cannot say it, on ``/ground_sim/cmd/throttle`` and ``.../brakes``);
:func:`fly` closes the same loop offline around :class:`ground_sim.sim.Simulator`, through the
simulator node's own command arbitration (:class:`ground_sim.command_mux.CommandMux`) and,
for a fly-by-wire profile, the FBW node's loop (:class:`ground_sim.fbw.FbwLoop`).

Phases
------
Always in this order (a phase whose condition already holds is passed through in the same
step; ``abort`` and ``engine_failure`` only when the profile asks for them)::

    hold -> spool -> release -> roll [-> engine_failure] -> rotate -> climb -> done
                                   \\-> abort -> done

``hold``
    Brakes on, idle, stick neutral, for ``hold.duration_s`` [s].
``spool``
    Brakes on, thrust levers at ``spool.throttle`` for ``spool.duration_s`` [s].
``release``
    Brakes off, levers at ``release.throttle`` (take-off thrust) for ``release.duration_s``.
``roll``
    Stick neutral until V_R (``v_r_kt``, or :func:`ground_sim.trim.rotation_speed` of the
    aircraft), calibrated airspeed.
``engine_failure``
    At ``engine_failure.at_kt`` during the roll one lever goes to 0 (sent on
    ``/ground_sim/cmd/throttle`` from then on, since the joystick has one thrust channel),
    and the roll continues to V_R.
``abort``
    At ``abort.at_kt`` (before V_R): idle, ``abort.brake`` on both brakes, stick neutral,
    until the ground speed is below ``abort.stop_speed_mps``.
``rotate``
    Pitch towards ``rotate.target_pitch_deg`` at ``rotate.rate_deg_s``, until no wheel
    carries weight. ``control: direct``: the stick is the elevator of a PD on the attitude
    (:class:`ground_sim.takeoff.PitchPilot`) through the inverse of the direct law;
    ``control: fbw``: the stick is a pitch-rate demand (:func:`ground_sim.takeoff.fbw_stick`).
    ``rotate.full_aft`` holds full aft stick instead (an abusive rotation).
``climb``
    The same pitch control (towards ``climb.pitch_deg`` if given) until the wheel height
    reaches ``climb.height_ft``.
``done``
    Terminal; the last command of the phase before is repeated.

In every phase a lateral pilot (``lateral``) holds the runway centre line with the pedals
(heading and lateral offset) and the wings level with the stick.

Joystick encoding
-----------------
Each step's command is encoded as ``Joy`` axes and buttons with the *inverse* of the
joystick mapping of ``config/joystick.yaml`` (:func:`joy_from_command`), deadman buttons
held, so that ``ground_sim.pilot.pilot_command`` in the simulator decodes it back. The
encoding is checked by decoding it: a throttle or brake pair the mapping cannot express
(the two engines differ, both brakes share one axis but differ, a channel unmapped) is also
sent as an override pair.

Profiles
--------
YAML under ``config/pilots/`` (one top-level key ``pilot``), loaded strictly by
:func:`load_profile`: an unknown key is an error that names it. Speeds in kt, angles in
deg, heights in ft, times in s; everything inside is SI.

"""

from dataclasses import dataclass
from dataclasses import field
from dataclasses import fields
from dataclasses import replace
import math
import os
import struct
import typing

from ground_sim.params import config_path
from ground_sim.params import load_yaml
from ground_sim.pilot import CHANNEL_RANGES
from ground_sim.pilot import CHANNELS as JOY_CHANNELS
from ground_sim.pilot import JoystickMapping
from ground_sim.pilot import load_mapping
from ground_sim.pilot import pilot_command
from ground_sim.pilot import PilotCommand
from ground_sim.takeoff import fbw_stick
from ground_sim.takeoff import PitchPilot
from ground_sim.units import DEG
from ground_sim.units import FT
from ground_sim.units import KT

PHASES = ('hold', 'spool', 'release', 'roll', 'engine_failure', 'abort', 'rotate', 'climb',
          'done')
CONTROLS = ('direct', 'fbw')
ENGINES = ('left', 'right')

#: entries of /ground_sim/state read by the pilot (state.STATE_NAMES)
STATE_FIELDS = ('p', 'q', 'r', 'x_e', 'y_e', 'phi', 'theta', 'psi')
#: entries of /ground_sim/outputs read by the pilot (state.OUTPUT_NAMES)
OUTPUT_FIELDS = ('v_cal', 'ground_speed', 'h_gear', 'wow_nose', 'wow_left', 'wow_right')

#: smallest Joy sizes produced (those of a gamepad through joy_node)
MIN_AXES = 8
MIN_BUTTONS = 11

_TOL = 1e-4   # [-] largest decode error of an encoded channel before an override is sent


class ProfileError(ValueError):
    """A pilot profile with an unknown key, a missing file or an invalid value."""


# ---------------------------------------------------------------------------------- profile
def _f(default, unit='', lo=None, hi=None, doc=''):
    """Field with a unit and an admissible range [lo, hi] (None: open)."""
    return field(default=default, metadata={'unit': unit, 'range': (lo, hi), 'doc': doc})


def _section(cls):
    return field(default_factory=cls, metadata={'section': True})


def _optional(cls):
    return field(default=None, metadata={'section': True, 'optional': cls})


@dataclass(frozen=True)
class HoldSpec:
    """``hold``: brakes on, idle."""

    duration_s: float = _f(2.0, 's', 0.0, 3600.0)


@dataclass(frozen=True)
class SpoolSpec:
    """``spool``: brakes on, levers up."""

    throttle: float = _f(0.4, '1', 0.0, 1.0)
    duration_s: float = _f(3.0, 's', 0.0, 3600.0)


@dataclass(frozen=True)
class ReleaseSpec:
    """``release``: brakes off, take-off thrust."""

    throttle: float = _f(1.0, '1', 0.0, 1.0)
    duration_s: float = _f(0.5, 's', 0.0, 3600.0)


@dataclass(frozen=True)
class RotateSpec:
    """``rotate``: attitude ramp at V_R, or full aft stick."""

    rate_deg_s: float = _f(2.5, 'deg/s', 0.1, 20.0)
    target_pitch_deg: float = _f(8.0, 'deg', 0.0, 25.0)
    full_aft: bool = _f(False)


@dataclass(frozen=True)
class ClimbSpec:
    """``climb``: hold the attitude until a wheel height."""

    height_ft: float = _f(35.0, 'ft', 0.0, 10000.0)
    pitch_deg: typing.Optional[float] = _f(None, 'deg', 0.0, 25.0,
                                           'climb attitude; null = rotate.target_pitch_deg')


@dataclass(frozen=True)
class AbortSpec:
    """``abort``: rejected takeoff."""

    at_kt: float = _f(120.0, 'kt', 0.0, 400.0)
    brake: float = _f(1.0, '1', 0.0, 1.0)
    stop_speed_mps: float = _f(0.5, 'm/s', 0.01, 10.0)


@dataclass(frozen=True)
class EngineFailureSpec:
    """``engine_failure``: one lever to 0 at a speed."""

    at_kt: float = _f(145.0, 'kt', 0.0, 400.0)
    engine: str = _f('left', doc='left or right')

    def __post_init__(self):
        """Check the engine name."""
        if self.engine not in ENGINES:
            raise ProfileError(f'engine_failure.engine: {self.engine!r} is not one of '
                               f'{", ".join(ENGINES)}')


@dataclass(frozen=True)
class PitchGains:
    """
    Pitch pilot gains: PD on the attitude (direct law), attitude easing (FBW).

    Direct law: elevator = -(k_theta e + k_q (q_ref - q) + k_i integral(e)) with
    e = theta_ref - theta (the integral runs once airborne, the pilot trimming out a
    steady attitude error); FBW: :func:`ground_sim.takeoff.fbw_stick` with ``fbw_k_theta``.

    """

    k_theta: float = _f(3.0, 'rad/rad', 0.0, 100.0)
    k_q: float = _f(1.5, 's', 0.0, 100.0)
    k_i: float = _f(1.0, '1/s', 0.0, 100.0, 'elevator per integrated attitude error, '
                                            'from the main-gear lift-off on')
    fbw_k_theta: float = _f(1.0, '1/s', 0.0, 100.0)


@dataclass(frozen=True)
class LateralGains:
    """
    Lateral pilot: pedals on heading and centre-line offset, stick on bank.

    pedal = -(k_psi e + k_r r + k_i integral(e)) with e = psi - psi_ref and
    psi_ref = -k_y y_e - k_vy dy_e/dt limited to +-psi_ref_max_deg (the integral, limited to
    full pedal, is the pilot's rudder trim, e.g. after an engine failure); roll stick =
    -(k_phi phi + k_p p). Pedal right and stick right are positive.

    """

    enabled: bool = _f(True)
    k_psi: float = _f(20.0, '1/rad', 0.0, 1000.0)
    k_r: float = _f(8.0, 's', 0.0, 1000.0)
    k_i: float = _f(10.0, '1/(rad s)', 0.0, 1000.0)
    k_y: float = _f(0.003, 'rad/m', 0.0, 10.0)
    k_vy: float = _f(0.012, 'rad s/m', 0.0, 10.0)
    psi_ref_max_deg: float = _f(3.0, 'deg', 0.0, 30.0)
    k_phi: float = _f(2.0, '1/rad', 0.0, 1000.0)
    k_p: float = _f(1.0, 's', 0.0, 1000.0)


@dataclass(frozen=True)
class Profile:
    """
    A scripted takeoff (see the module docstring for the phases).

    Attributes
    ----------
    name : str
        Label (the file name when loaded).
    description : str
        Free text.
    control : str
        ``direct`` (stick = elevator) or ``fbw`` (stick = pitch-rate demand).
    v_r_kt : float or None
        Rotation speed [kt]; None: ``rotation_speed(aircraft)``.
    hold, spool, release, rotate, climb : section dataclasses
    abort : AbortSpec or None
    engine_failure : EngineFailureSpec or None
    pitch : PitchGains
    lateral : LateralGains

    """

    name: str = _f('')
    description: str = _f('')
    control: str = _f('direct', doc='direct or fbw')
    v_r_kt: typing.Optional[float] = _f(None, 'kt', 30.0, 400.0)
    hold: HoldSpec = _section(HoldSpec)
    spool: SpoolSpec = _section(SpoolSpec)
    release: ReleaseSpec = _section(ReleaseSpec)
    rotate: RotateSpec = _section(RotateSpec)
    climb: ClimbSpec = _section(ClimbSpec)
    abort: typing.Optional[AbortSpec] = _optional(AbortSpec)
    engine_failure: typing.Optional[EngineFailureSpec] = _optional(EngineFailureSpec)
    pitch: PitchGains = _section(PitchGains)
    lateral: LateralGains = _section(LateralGains)

    def __post_init__(self):
        """Check the control mode."""
        if self.control not in CONTROLS:
            raise ProfileError(f'control: {self.control!r} is not one of {", ".join(CONTROLS)}')


def _value(f, raw, where):
    """Validate one scalar field against its default's type and its range."""
    default = f.default
    if raw is None:
        if typing.get_origin(f.type) is typing.Union:
            return None
        raise ProfileError(f'{where}: may not be null')
    if isinstance(default, bool):
        if not isinstance(raw, bool):
            raise ProfileError(f'{where}: expected true or false, got {raw!r}')
        return raw
    if isinstance(default, str):
        if not isinstance(raw, str):
            raise ProfileError(f'{where}: expected a string, got {raw!r}')
        return raw
    if isinstance(raw, bool) or not isinstance(raw, (int, float)) or not math.isfinite(raw):
        unit = f.metadata.get('unit')
        raise ProfileError(f'{where}: expected a finite number [{unit}], got {raw!r}')
    lo, hi = f.metadata.get('range', (None, None))
    if (lo is not None and raw < lo) or (hi is not None and raw > hi):
        raise ProfileError(f'{where}: {raw} is outside [{lo}, {hi}] [{f.metadata["unit"]}]')
    return float(raw)


def _build(cls, data, where):
    """Build dataclass ``cls`` from a mapping; unknown keys are errors naming them."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ProfileError(f'{where}: expected a mapping, got {type(data).__name__}')
    names = [f.name for f in fields(cls)]
    unknown = sorted(str(k) for k in data if k not in names)
    if unknown:
        raise ProfileError(f'{where}: unknown key(s) {", ".join(unknown)} '
                           f'(expected {", ".join(names)})')
    kwargs = {}
    for f in fields(cls):
        if f.name not in data:
            continue
        key = f'{where}.{f.name}'
        raw = data[f.name]
        meta = f.metadata
        if meta.get('optional') is not None:
            kwargs[f.name] = None if raw is None else _build(meta['optional'], raw, key)
        elif meta.get('section'):
            kwargs[f.name] = _build(f.default_factory, raw, key)
        else:
            kwargs[f.name] = _value(f, raw, key)
    try:
        return cls(**kwargs)
    except ProfileError as exc:
        raise ProfileError(f'{where}: {exc}') from None


def profile_from_dict(data, name=''):
    """
    Build a :class:`Profile` from the parsed YAML (top-level key ``pilot``).

    Parameters
    ----------
    data : dict
        ``{'pilot': {...}}``.
    name : str
        Default for ``pilot.name``.

    Returns
    -------
    Profile

    Raises
    ------
    ProfileError
        Naming the first unknown key or invalid value.

    """
    if not isinstance(data, dict) or set(data) != {'pilot'}:
        raise ProfileError('expected exactly one top-level key "pilot"')
    profile = _build(Profile, data['pilot'], 'pilot')
    if not profile.name:
        profile = replace(profile, name=name)
    return profile


def profile_path(name_or_path):
    """
    Resolve a profile name (``config/pilots/<name>.yaml``) or a path.

    Parameters
    ----------
    name_or_path : str
        ``normal_takeoff`` or a path to a YAML file.

    Returns
    -------
    str

    Raises
    ------
    ProfileError
        When neither a file of that path nor a profile of that name exists.

    """
    text = str(name_or_path)
    if os.sep in text or text.endswith(('.yaml', '.yml')) or os.path.isfile(text):
        if not os.path.isfile(text):
            raise ProfileError(f'pilot profile {text}: no such file')
        return text
    try:
        return config_path('pilots', text + '.yaml')
    except FileNotFoundError:
        raise ProfileError(f'no pilot profile named {text!r} (known: '
                           f'{", ".join(available_profiles())})') from None


def available_profiles():
    """
    List the profile names under ``config/pilots/``.

    Returns
    -------
    list of str

    """
    try:
        folder = os.path.dirname(config_path('pilots', 'normal_takeoff.yaml'))
    except FileNotFoundError:
        return []
    return sorted(f[:-5] for f in os.listdir(folder) if f.endswith('.yaml'))


def load_profile(name_or_path):
    """
    Load a pilot profile strictly.

    Parameters
    ----------
    name_or_path : str
        Name in ``config/pilots`` or a YAML path.

    Returns
    -------
    Profile

    Raises
    ------
    ProfileError
        Missing file, invalid YAML, unknown key or invalid value (with the file name).

    """
    path = profile_path(name_or_path)
    try:
        data = load_yaml(path)
    except Exception as exc:  # noqa: BLE001 - YAML syntax errors of any kind
        raise ProfileError(f'{path}: not valid YAML: {exc}') from None
    base = os.path.splitext(os.path.basename(path))[0]
    try:
        return profile_from_dict(data, base)
    except ProfileError as exc:
        raise ProfileError(f'{path}: {exc}') from None


# ---------------------------------------------------------------------------------- joystick
def _inverse_channel(ch, value, lo):
    """Axis value that the channel maps to ``value`` (None when not reachable)."""
    if ch.axis < 0 or ch.scale == 0.0:
        return None
    w = 0.0
    if value != 0.0:
        mag = abs(value) if lo < 0.0 else value
        w = mag * (1.0 - ch.deadband) + ch.deadband
        if lo < 0.0:
            w = math.copysign(w, value)
    return min(max((w - ch.offset) / ch.scale, -1.0), 1.0)


def to_float32(values):
    """
    Round floats to float32, as ``Joy.axes`` carries them.

    Parameters
    ----------
    values : sequence of float

    Returns
    -------
    tuple of float

    """
    return tuple(struct.unpack(f'{len(values)}f', struct.pack(f'{len(values)}f', *values)))


def joy_from_command(cmd, mapping, n_axes=MIN_AXES, n_buttons=MIN_BUTTONS):
    """
    Encode a pilot command as Joy axes and buttons: the inverse of the joystick mapping.

    Channels that share an axis are encoded in the order of ``ground_sim.pilot.CHANNELS``
    (the last one wins); unmapped axes read their neutral value of joy_node (0, except the
    axes a channel at its neutral value fixes). Deadman buttons read 1 when ``cmd.deadman``.
    Check the result with :func:`ground_sim.pilot.pilot_command`: :func:`encode` does.

    Parameters
    ----------
    cmd : PilotCommand
    mapping : JoystickMapping
    n_axes, n_buttons : int
        Smallest sizes; grown to cover the mapped axes and deadman buttons.

    Returns
    -------
    tuple
        ``(axes, buttons)``: tuple of float [-1, 1] and tuple of int.

    """
    axes_used = [getattr(mapping, c).axis for c in JOY_CHANNELS]
    n_axes = max(int(n_axes), max(axes_used) + 1)
    n_buttons = max(int(n_buttons), max(mapping.deadman_buttons, default=-1) + 1)
    axes = [0.0] * n_axes
    for name in JOY_CHANNELS:
        ch = getattr(mapping, name)
        lo, hi = CHANNEL_RANGES[name]
        v = min(max(float(getattr(cmd, name)), lo), hi)
        a = _inverse_channel(ch, v, lo)
        if a is not None:
            axes[ch.axis] = a
    buttons = [0] * n_buttons
    if cmd.deadman:
        for b in mapping.deadman_buttons:
            buttons[b] = 1
    return tuple(axes), tuple(buttons)


def check_mapping(mapping):
    """
    Check that a mapping lets the scripted pilot move stick and pedals independently.

    Parameters
    ----------
    mapping : JoystickMapping

    Raises
    ------
    ProfileError
        When pitch, roll or yaw is unmapped or shares its axis with another channel.

    """
    for name in ('pitch', 'roll', 'yaw'):
        ch = getattr(mapping, name)
        if ch.axis < 0 or ch.scale == 0.0:
            raise ProfileError(f'joystick mapping: {name} is not mapped to an axis')
        others = [o for o in JOY_CHANNELS if o != name and getattr(mapping, o).axis == ch.axis]
        if others:
            raise ProfileError(f'joystick mapping: {name} shares axis {ch.axis} with '
                               f'{", ".join(others)}')


@dataclass(frozen=True)
class Demand:
    """
    What the pilot wants this step (normalized, signs of ``ground_sim.pilot``).

    Attributes
    ----------
    pitch, roll, yaw : float
        Stick and pedals [-1, 1].
    throttle_left, throttle_right : float
        Levers [0, 1].
    brake_left, brake_right : float
        Brakes [0, 1].

    """

    pitch: float = 0.0
    roll: float = 0.0
    yaw: float = 0.0
    throttle_left: float = 0.0
    throttle_right: float = 0.0
    brake_left: float = 1.0
    brake_right: float = 1.0


@dataclass(frozen=True)
class PilotOutput:
    """
    One step of the scripted pilot: what to publish.

    Attributes
    ----------
    phase : str
        Phase after this step (one of ``PHASES``).
    demand : Demand
        The wanted command.
    command : PilotCommand
        What the simulator decodes from ``axes``/``buttons`` (deadman held).
    axes : tuple of float
        ``Joy.axes`` [-1, 1] (float32 values).
    buttons : tuple of int
        ``Joy.buttons``.
    throttle : tuple of float or None
        ``[left, right]`` for ``/ground_sim/cmd/throttle`` [0, 1], or None.
    brakes : tuple of float or None
        ``[left, right]`` for ``/ground_sim/cmd/brakes`` [0, 1], or None.

    """

    phase: str
    demand: Demand
    command: PilotCommand
    axes: tuple
    buttons: tuple
    throttle: typing.Optional[tuple] = None
    brakes: typing.Optional[tuple] = None


def encode(demand, mapping, phase='', force_throttle=False, force_brakes=False):
    """
    Encode a :class:`Demand` as Joy axes/buttons plus the override pairs it needs.

    Parameters
    ----------
    demand : Demand
    mapping : JoystickMapping
    phase : str
        Copied into the output.
    force_throttle, force_brakes : bool
        Send the override pair even when the joystick expresses it.

    Returns
    -------
    PilotOutput

    """
    cmd = PilotCommand(
        pitch=demand.pitch, roll=demand.roll, yaw=demand.yaw,
        throttle=max(demand.throttle_left, demand.throttle_right),
        brake_left=demand.brake_left, brake_right=demand.brake_right, deadman=True)
    axes, buttons = joy_from_command(cmd, mapping)
    axes = to_float32(axes)
    decoded = pilot_command(axes, buttons, mapping)
    throttle = brakes = None
    if (force_throttle or abs(decoded.throttle - demand.throttle_left) > _TOL
            or abs(decoded.throttle - demand.throttle_right) > _TOL):
        throttle = (demand.throttle_left, demand.throttle_right)
    if (force_brakes or abs(decoded.brake_left - demand.brake_left) > _TOL
            or abs(decoded.brake_right - demand.brake_right) > _TOL):
        brakes = (demand.brake_left, demand.brake_right)
    return PilotOutput(phase, demand, decoded, axes, buttons, throttle, brakes)


# ---------------------------------------------------------------------------------- samples
@dataclass(frozen=True)
class Sample:
    """
    What the pilot reads from the simulator (SI, rad).

    Attributes
    ----------
    t : float
        Simulation time of the sample [s].
    v_cal, ground_speed : float
        Calibrated airspeed and ground speed [m/s].
    h_gear : float
        Lowest wheel height above the runway [m].
    wow_nose, wow_main : bool
        Weight on the nose wheel; on either main gear.
    theta, q, phi, p, psi, r : float
        Pitch, pitch rate, bank, roll rate, heading, yaw rate [rad, rad/s].
    x_e, y_e : float
        Along-runway position and offset to the right of the centre line [m].

    """

    t: float
    v_cal: float
    ground_speed: float
    h_gear: float
    wow_nose: bool
    wow_main: bool
    theta: float
    q: float
    phi: float = 0.0
    p: float = 0.0
    psi: float = 0.0
    r: float = 0.0
    x_e: float = 0.0
    y_e: float = 0.0


def sample_from_named(t, state, outputs):
    """
    Build a :class:`Sample` from named values of ``/ground_sim/state`` and ``/outputs``.

    Parameters
    ----------
    t : float
        Simulation time [s].
    state : dict
        ``state.STATE_NAMES`` name -> value; needs ``STATE_FIELDS``.
    outputs : dict
        ``state.OUTPUT_NAMES`` name -> value; needs ``OUTPUT_FIELDS``.

    Returns
    -------
    Sample

    Raises
    ------
    KeyError
        Naming a missing entry.

    """
    missing = [n for n in STATE_FIELDS if n not in state] + \
        [n for n in OUTPUT_FIELDS if n not in outputs]
    if missing:
        raise KeyError(f'missing entries: {", ".join(missing)}')
    return Sample(
        t=float(t), v_cal=float(outputs['v_cal']), ground_speed=float(outputs['ground_speed']),
        h_gear=float(outputs['h_gear']), wow_nose=outputs['wow_nose'] > 0.5,
        wow_main=outputs['wow_left'] > 0.5 or outputs['wow_right'] > 0.5,
        theta=float(state['theta']), q=float(state['q']), phi=float(state['phi']),
        p=float(state['p']), psi=float(state['psi']), r=float(state['r']),
        x_e=float(state['x_e']), y_e=float(state['y_e']))


def sample_from_sim(sim):
    """
    Build a :class:`Sample` from a :class:`ground_sim.sim.Simulator`.

    Parameters
    ----------
    sim : Simulator

    Returns
    -------
    Sample

    """
    from ground_sim.state import OUTPUT_NAMES
    from ground_sim.state import STATE_NAMES
    x = sim.x
    y = sim.y
    return sample_from_named(sim.t, dict(zip(STATE_NAMES, x)), dict(zip(OUTPUT_NAMES, y)))


# ---------------------------------------------------------------------------------- pilot
def elevator_to_stick(elevator, aircraft):
    """
    Invert the direct law's pitch channel: the stick that commands ``elevator``.

    Parameters
    ----------
    elevator : float
        Elevator [rad], positive trailing edge down (nose down).
    aircraft : Aircraft
        Gives ``actuators.elevator_limits`` [rad].

    Returns
    -------
    float
        Pitch stick [-1, 1], aft positive.

    """
    lo, hi = aircraft.actuators.elevator_limits
    stick = elevator / lo if elevator < 0.0 else -elevator / hi
    return min(max(stick, -1.0), 1.0)


def _clamp1(v):
    return min(max(v, -1.0), 1.0)


class ScriptedPilot:
    """
    The profile's state machine; call :meth:`step` with each new simulator sample.

    Parameters
    ----------
    profile : Profile
    aircraft : Aircraft, optional
        For V_R and the elevator limits; the default aircraft when None.
    mapping : JoystickMapping, optional
        Joystick mapping (``config/joystick.yaml`` when None).
    q_max : float, optional
        Pitch-rate demand of full aft stick of the FBW law [rad/s]; from
        ``config/control_laws.yaml`` when None.

    Attributes
    ----------
    phase : str
        Current phase.
    events : dict
        Name -> ``{'t_s', 'v_cal_kt', 'x_m', 'ground_speed_mps'}`` at each phase entry and at
        ``nose_wheel_liftoff``, ``main_gear_liftoff``, ``engine_failure`` (the failure
        itself), ``stop`` (end of an abort) and ``height_reached`` (end of the climb).
    transitions : list of tuple
        ``(phase, t)`` in order of entry.
    v_r : float
        Rotation speed [m/s].

    """

    def __init__(self, profile, aircraft=None, mapping=None, q_max=None):
        if aircraft is None:
            from ground_sim.params import load_aircraft
            aircraft = load_aircraft()
        if mapping is None:
            mapping = load_mapping()
        if not isinstance(mapping, JoystickMapping):
            raise TypeError('mapping must be a ground_sim.pilot.JoystickMapping')
        check_mapping(mapping)
        if q_max is None:
            from ground_sim.control_laws import load_pitch_law_config
            q_max = load_pitch_law_config().q_max
        from ground_sim.trim import rotation_speed
        self.profile = profile
        self.aircraft = aircraft
        self.mapping = mapping
        self.q_max = float(q_max)
        self.v_r = rotation_speed(aircraft) if profile.v_r_kt is None else profile.v_r_kt * KT
        if profile.abort is not None and profile.abort.at_kt * KT >= self.v_r:
            raise ProfileError(f'{profile.name}: abort.at_kt {profile.abort.at_kt} is not below '
                               f'V_R {self.v_r / KT:.1f} kt')
        self._pitch_pilot = PitchPilot(profile.pitch.k_theta, profile.pitch.k_q)
        self.reset()

    def reset(self):
        """Start again from ``hold`` at the next sample."""
        self.phase = 'hold'
        self.events = {}
        self.transitions = []
        self._t_phase = None
        self._last = None
        self._last_t = None
        self._engine_out = False
        self._law_phase = 'hold'
        self._theta0 = 0.0
        self._t_rot = None
        self._prev_y = None
        self._vy = 0.0
        self._dt = 0.0
        self._pedal_trim = 0.0
        self._theta_int = 0.0

    @property
    def done(self):
        """True once the profile is finished."""
        return self.phase == 'done'

    @property
    def rotating(self):
        """True from the start of the rotation on."""
        return self._t_rot is not None

    @property
    def engine_out(self):
        """True after the engine failure."""
        return self._engine_out

    def _event(self, name, s):
        if name not in self.events:
            self.events[name] = {'t_s': s.t, 'v_cal_kt': s.v_cal / KT, 'x_m': s.x_e,
                                 'ground_speed_mps': s.ground_speed}

    def _enter(self, phase, s):
        self.phase = phase
        self._t_phase = s.t
        self.transitions.append((phase, s.t))
        self._event(phase, s)
        if phase != 'done':
            self._law_phase = phase   # the phase whose command 'done' repeats
        if phase == 'rotate':
            self._t_rot = s.t
            self._theta0 = s.theta

    def _elapsed(self, s):
        return s.t - self._t_phase

    def _next(self, s):
        """Return the phase that follows the current one for sample ``s`` (or None)."""
        p = self.profile
        ph = self.phase
        if ph == 'hold':
            return 'spool' if self._elapsed(s) >= p.hold.duration_s else None
        if ph == 'spool':
            return 'release' if self._elapsed(s) >= p.spool.duration_s else None
        if ph in ('release', 'roll', 'engine_failure'):
            if p.abort is not None and s.v_cal >= p.abort.at_kt * KT:
                return 'abort'
            if ph == 'release':
                # at least one step with the brakes off, whatever the duration
                t = self._elapsed(s)
                return 'roll' if t > 0.0 and t >= p.release.duration_s else None
            if ph == 'roll' and self._engine_out:
                return 'engine_failure'
            return 'rotate' if s.v_cal >= self.v_r else None
        if ph == 'rotate':
            return 'climb' if not (s.wow_main or s.wow_nose) else None
        if ph == 'climb':
            return 'done' if s.h_gear >= p.climb.height_ft * FT else None
        if ph == 'abort':
            return 'done' if s.ground_speed < p.abort.stop_speed_mps else None
        return None

    def _watch(self, s):
        """Record the gear events and trigger the engine failure."""
        ef = self.profile.engine_failure
        if (ef is not None and not self._engine_out
                and self.phase in ('release', 'roll', 'rotate', 'climb')
                and s.v_cal >= ef.at_kt * KT):
            self._engine_out = True
            self._event('engine_failure', s)
        if self._t_rot is not None:
            if not s.wow_nose:
                self._event('nose_wheel_liftoff', s)
            if not (s.wow_main or s.wow_nose):
                self._event('main_gear_liftoff', s)

    def step(self, s):
        """
        Advance with a new simulator sample and return what to publish.

        A sample older than the previous one (out of order) changes nothing: the previous
        output is returned again.

        Parameters
        ----------
        s : Sample

        Returns
        -------
        PilotOutput

        """
        if self._last is not None and s.t < self._last_t:
            return self._last
        if self._t_phase is None:
            self._enter('hold', s)
        self._watch(s)
        for _ in range(len(PHASES)):
            nxt = self._next(s)
            if nxt is None:
                break
            self._enter(nxt, s)
            if nxt == 'done':
                self._event('stop' if self._law_phase == 'abort' else 'height_reached', s)
        self._update_rates(s)
        out = encode(self._demand(s), self.mapping, self.phase,
                     force_throttle=self._engine_out)
        self._last = out
        self._last_t = s.t
        return out

    def _update_rates(self, s):
        self._dt = 0.0
        if self._prev_y is not None and s.t > self._prev_y[0]:
            self._dt = s.t - self._prev_y[0]
            self._vy = (s.y_e - self._prev_y[1]) / self._dt
        self._prev_y = (s.t, s.y_e)

    def hold_output(self):
        """
        Return the output for stale simulator data: brakes on, idle, stick neutral.

        The phase is kept; an override already in use (engine failure) is sent as idle.

        Returns
        -------
        PilotOutput

        """
        demand = Demand(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0)
        return encode(demand, self.mapping, self.phase, force_throttle=self._engine_out)

    # ------------------------------------------------------------------ the pilot's hands
    def _throttles(self, lever):
        left = right = lever
        if self._engine_out:
            if self.profile.engine_failure.engine == 'left':
                left = 0.0
            else:
                right = 0.0
        return left, right

    def _lateral(self, s):
        g = self.profile.lateral
        if not g.enabled:
            return 0.0, 0.0
        lim = g.psi_ref_max_deg * DEG
        psi_ref = min(max(-g.k_y * s.y_e - g.k_vy * self._vy, -lim), lim)
        err = s.psi - psi_ref
        self._pedal_trim = _clamp1(self._pedal_trim - g.k_i * err * self._dt)
        yaw = _clamp1(-(g.k_psi * err + g.k_r * s.r) + self._pedal_trim)
        roll = _clamp1(-(g.k_phi * s.phi + g.k_p * s.p))
        return roll, yaw

    def _pitch(self, s):
        """Pitch stick of the rotate/climb law."""
        rot = self.profile.rotate
        if rot.full_aft:
            return 1.0
        rate = rot.rate_deg_s * DEG
        target = rot.target_pitch_deg * DEG
        if self._law_phase == 'climb' and self.profile.climb.pitch_deg is not None:
            target = self.profile.climb.pitch_deg * DEG
        if self.profile.control == 'fbw':
            return fbw_stick(s.theta, rate, target, self.q_max,
                             k_theta=self.profile.pitch.fbw_k_theta)
        ramp = self._theta0 + rate * (s.t - self._t_rot)
        if target >= self._theta0:
            theta_ref = min(ramp, target)
        else:
            theta_ref = max(self._theta0 - rate * (s.t - self._t_rot), target)
        q_ref = rate if theta_ref < target else 0.0
        elevator = self._pitch_pilot.elevator(s.theta, s.q, theta_ref, q_ref)
        if 'main_gear_liftoff' in self.events:
            lo, hi = self.aircraft.actuators.elevator_limits
            self._theta_int += (theta_ref - s.theta) * self._dt
            k_i = self.profile.pitch.k_i
            if k_i > 0.0:   # anti-windup: the integral alone stays within the elevator range
                self._theta_int = min(max(self._theta_int, -hi / k_i), -lo / k_i)
            elevator -= k_i * self._theta_int
        return elevator_to_stick(elevator, self.aircraft)

    def _demand(self, s):
        p = self.profile
        law = self._law_phase
        roll, yaw = self._lateral(s)
        if law == 'hold':
            tl, tr = self._throttles(0.0)
            return Demand(0.0, roll, yaw, tl, tr, 1.0, 1.0)
        if law == 'spool':
            tl, tr = self._throttles(p.spool.throttle)
            return Demand(0.0, roll, yaw, tl, tr, 1.0, 1.0)
        if law == 'abort':
            b = p.abort.brake
            return Demand(0.0, roll, yaw, 0.0, 0.0, b, b)
        tl, tr = self._throttles(p.release.throttle)
        pitch = 0.0 if law in ('release', 'roll', 'engine_failure') else self._pitch(s)
        return Demand(pitch, roll, yaw, tl, tr, 0.0, 0.0)


# ---------------------------------------------------------------------------------- offline
@dataclass
class FlightResult:
    """
    An offline flight of a profile (:func:`fly`).

    Attributes
    ----------
    events : dict
        The pilot's events (see :class:`ScriptedPilot`).
    transitions : list of tuple
        ``(phase, t)`` in order.
    summary : dict
        Key numbers (SI, plus degrees and kt where named so).
    history : dict
        Name -> list, one entry per pilot step.
    reason : str
        Why the flight ended (``done``, ``time limit`` or the simulator's reason).

    """

    events: dict
    transitions: list
    summary: dict
    history: dict = field(repr=False)
    reason: str = ''


HISTORY = ('t', 'phase', 'v_cal', 'ground_speed', 'x_e', 'y_e', 'psi', 'theta', 'h_gear',
           'stick_pitch', 'stick_roll', 'pedal', 'throttle_l', 'throttle_r', 'brake',
           'delta_e', 'delta_r', 'tail_clearance')


def fly(profile, sim=None, mapping=None, rate_hz=50.0, t_max=150.0):
    """
    Fly a profile offline through the simulator node's and the FBW node's pure logic.

    Each pilot step encodes the command as Joy axes (float32) and buttons, which
    :func:`ground_sim.pilot.pilot_command` decodes into :class:`ground_sim.command_mux.
    CommandMux` as the sim node does, with the override pairs on its throttle and brake
    inputs; a ``fbw`` profile also runs :class:`ground_sim.fbw.FbwLoop` at the law's rate
    on the same Joy, its elevator going in as a ``surfaces`` command.

    Parameters
    ----------
    profile : Profile or str
        Profile or its name/path.
    sim : Simulator, optional
        Reset to rest first; a default simulator (1 ms step) when None.
    mapping : JoystickMapping, optional
        ``config/joystick.yaml`` when None.
    rate_hz : float
        Pilot rate [Hz] (must divide the physics rate, and be a divisor of the law's rate
        for ``fbw``).
    t_max : float
        Time limit [s].

    Returns
    -------
    FlightResult

    """
    from ground_sim.command_mux import CommandMux
    from ground_sim.control_laws import load_pitch_law_config
    from ground_sim.control_laws import PitchLaw
    from ground_sim.control_laws import TailGeometry
    from ground_sim.fbw import FbwLoop
    from ground_sim.sim import Simulator
    from ground_sim.state import OUTPUT_NAMES
    from ground_sim.state import STATE_NAMES
    from ground_sim.state import X
    from ground_sim.state import Y

    if isinstance(profile, str):
        profile = load_profile(profile)
    sim = sim or Simulator()
    sim.reset()
    ac = sim.aircraft
    mapping = load_mapping() if mapping is None else mapping
    law_cfg = load_pitch_law_config()
    pilot = ScriptedPilot(profile, ac, mapping, q_max=law_cfg.q_max)
    mux = CommandMux(ac, throttle_timeout=0.5, brakes_timeout=0.5, surfaces_timeout=0.5,
                     joystick_deadline=1e9)
    fbw = None
    pilot_steps = max(1, int(round(1.0 / (rate_hz * sim.dt))))
    chunk = pilot_steps
    if profile.control == 'fbw':
        fbw = FbwLoop(PitchLaw(law_cfg, TailGeometry.from_aircraft(ac)), stale_timeout=1.0,
                      joy_timeout=1e9, mapping=mapping)
        chunk = max(1, int(round(1.0 / (law_cfg.rate_hz * sim.dt))))
        if pilot_steps % chunk:
            raise ValueError('the pilot rate must divide the FBW law rate')
    hist = {k: [] for k in HISTORY}
    stats = {'max_abs_psi': 0.0, 'max_abs_y': 0.0, 'min_tail': math.inf, 'max_theta': -math.inf,
             'tail_strike': False}
    n = 0
    reason = 'time limit'
    out = None
    while sim.t < t_max:
        y = sim._y
        if n % pilot_steps == 0:
            s = sample_from_sim(sim)
            out = pilot.step(s)
            mux.joystick(pilot_command(out.axes, out.buttons, mapping), 0.0)
            if out.throttle is not None:
                mux.throttle(out.throttle, sim.t)
            if out.brakes is not None:
                mux.brakes(out.brakes, sim.t)
            if fbw is not None:
                fbw.on_joy(out.axes, out.buttons, 0.0)
            _record(hist, sim, out, s)
            if pilot.done:
                reason = 'done'
                break
        if fbw is not None:
            fbw.on_state(STATE_NAMES, sim.x, sim.t)
            fbw.on_outputs(OUTPUT_NAMES, y, sim.t)
            tick = fbw.tick(sim.t, 0.0)
            if tick.elevator is not None:
                mux.surfaces(('elevator',), (tick.elevator,), sim.t)
        u = mux.command(sim.t, 0.0)
        x = sim._xs
        stats['max_abs_psi'] = max(stats['max_abs_psi'], abs(x[X.PSI]))
        stats['max_abs_y'] = max(stats['max_abs_y'], abs(x[X.Y_E]))
        if pilot.rotating:
            stats['min_tail'] = min(stats['min_tail'], y[Y.TAIL_CLEARANCE])
            stats['max_theta'] = max(stats['max_theta'], x[X.THETA])
        stats['tail_strike'] = stats['tail_strike'] or bool(y[Y.TAIL_STRIKE] > 0.0)
        res = sim.step(u, n=chunk)
        n += chunk
        if res.terminated:
            reason = res.reason or 'terminated'
            break
    ev = pilot.events
    summary = {
        'profile': profile.name, 'control': profile.control, 'v_r_kt': pilot.v_r / KT,
        'completed': pilot.done, 'final_phase': pilot.phase,
        'tail_strike': bool(stats['tail_strike']),
        'max_pitch_deg': stats['max_theta'] / DEG if pilot.rotating else None,
        'min_tail_clearance_m': stats['min_tail'] if pilot.rotating else None,
        'max_abs_heading_deg': stats['max_abs_psi'] / DEG,
        'max_abs_lateral_offset_m': stats['max_abs_y'],
    }
    if 'stop' in ev:
        summary['stop_x_m'] = ev['stop']['x_m']
        summary['stop_distance_from_abort_m'] = ev['stop']['x_m'] - ev['abort']['x_m']
        summary['stop_distance_from_release_m'] = ev['stop']['x_m'] - ev['release']['x_m']
        summary['abort_t_s'] = ev['abort']['t_s']
        summary['stop_t_s'] = ev['stop']['t_s']
    if 'main_gear_liftoff' in ev:
        lo = ev['main_gear_liftoff']
        summary['liftoff_x_m'] = lo['x_m']
        summary['liftoff_t_s'] = lo['t_s']
        summary['liftoff_v_cal_kt'] = lo['v_cal_kt']
        i = _index_at(hist['t'], lo['t_s'])
        summary['liftoff_heading_deg'] = hist['psi'][i] / DEG
        summary['liftoff_lateral_offset_m'] = hist['y_e'][i]
    if 'height_reached' in ev:
        summary['height_reached_x_m'] = ev['height_reached']['x_m']
        summary['height_reached_t_s'] = ev['height_reached']['t_s']
    if 'engine_failure' in ev:
        summary['engine_failure_t_s'] = ev['engine_failure']['t_s']
        summary['engine_failure_v_cal_kt'] = ev['engine_failure']['v_cal_kt']
        summary['max_pedal'] = max((abs(v) for v, t in zip(hist['pedal'], hist['t'])
                                    if t >= ev['engine_failure']['t_s']), default=0.0)
    summary = {k: float(v) if isinstance(v, float) else v for k, v in summary.items()}
    return FlightResult(dict(ev), list(pilot.transitions), summary, hist, reason)


def _index_at(times, t):
    for i, ti in enumerate(times):
        if ti >= t:
            return i
    return len(times) - 1


def _record(hist, sim, out, s):
    from ground_sim.state import U
    from ground_sim.state import Y
    u = sim.u
    lag = sim.lag
    hist['t'].append(s.t)
    hist['phase'].append(out.phase)
    hist['v_cal'].append(s.v_cal)
    hist['ground_speed'].append(s.ground_speed)
    hist['x_e'].append(s.x_e)
    hist['y_e'].append(s.y_e)
    hist['psi'].append(s.psi)
    hist['theta'].append(s.theta)
    hist['h_gear'].append(s.h_gear)
    hist['stick_pitch'].append(out.command.pitch)
    hist['stick_roll'].append(out.command.roll)
    hist['pedal'].append(out.command.yaw)
    hist['throttle_l'].append(u[U.THROTTLE_L])
    hist['throttle_r'].append(u[U.THROTTLE_R])
    hist['brake'].append(0.5 * (u[U.BRAKE_L] + u[U.BRAKE_R]))
    hist['delta_e'].append(lag[0])
    hist['delta_r'].append(lag[3])
    hist['tail_clearance'].append(sim.y[Y.TAIL_CLEARANCE])
