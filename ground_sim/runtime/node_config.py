"""
Configuration of the simulator node: one frozen dataclass, the source of its ROS parameters.

No ROS here. ``ground_sim.nodes.sim_node`` declares one ROS parameter per leaf field of
:class:`SimNodeConfig` (nested groups give dotted names, ``trim.case``), with the
description, unit, range, choices and read-only flag taken from the field metadata of the
package schema (:mod:`ground_sim.schema`, :func:`parameter_specs`), and ``config/sim.yaml``
(``/**:`` + ``ros__parameters``) holds the same defaults (a test checks that they are
equal). :func:`config_from_values` lists every bad value in one :class:`ConfigError`.

Read-only parameters fix the physics and the loop structure: they can be overridden at
start-up (``--ros-args -p name:=value`` or ``--params-file``) but not changed at run time.

"""

from dataclasses import dataclass
from dataclasses import fields
from dataclasses import is_dataclass
from dataclasses import replace

from ground_sim.aircraft import config_path
from ground_sim.linear.cases import CASES
from ground_sim.schema import describe
from ground_sim.schema import group
from ground_sim.schema import leaf_fields
from ground_sim.schema import load_yaml
from ground_sim.schema import SchemaError
from ground_sim.schema import spec
from ground_sim.schema import validate

CLOCK_MODES = ('realtime', 'fast', 'paused')
EXECUTORS = ('events', 'single_threaded')
INITIAL_CONDITIONS = ('rest',) + CASES


class ConfigError(SchemaError):
    """Parameter values of a wrong type, out of range or not one of their choices (all listed)."""


def _p(default, doc, unit='', lo=None, hi=None, choices=None, read_only=False):
    """Return a schema field with the parameter metadata: doc, unit, range, choices, read-only."""
    return spec(default, unit, lo, hi, doc, choices=choices, read_only=read_only)


def _group(cls):
    return group(cls)


@dataclass(frozen=True, slots=True)
class TrimParams:
    """Operating point used by ``~/trim`` and by a trimmed initial condition."""

    case: str = _p('ground_roll', 'Trim case of ~/trim (ground_sim.linear.cases.CASES)',
                   choices=CASES)
    speed: float = _p(0.0, 'Airspeed of the trim; 0 = V_R of the aircraft (speeds.VR, '
                           'else Eq. 15)',
                      'm/s', 0.0, 300.0)
    theta_deg: float = _p(0.0, 'Pitch attitude (ground_roll) or its initial guess (other '
                               'cases); 0 = the case default', 'deg', -30.0, 30.0)
    h_cg: float = _p(0.0, 'CG height for air_roll and free_air; 0 = the case default',
                     'm', 0.0, 20000.0)

    def __post_init__(self):
        """Check types, ranges and choices."""
        validate(self, ConfigError, 'trim')


@dataclass(frozen=True, slots=True)
class CommandParams:
    """Freshness of the command topics, in simulation time (0 = a command never expires)."""

    throttle_timeout: float = _p(0.5, 'A /ground_sim/cmd/throttle command older than this '
                                      '(sim time) hands the levers back to the joystick; '
                                      '0 = never', 's', 0.0, 1.0e6)
    brakes_timeout: float = _p(0.5, 'A /ground_sim/cmd/brakes command older than this '
                                    '(sim time) hands the brakes back to the joystick; '
                                    '0 = never', 's', 0.0, 1.0e6)
    surfaces_timeout: float = _p(0.5, 'A /ground_sim/cmd/surfaces command older than this '
                                      '(sim time, per surface) hands the surface back to '
                                      'the direct law; 0 = never', 's', 0.0, 1.0e6)

    def __post_init__(self):
        """Check types and ranges."""
        validate(self, ConfigError, 'commands')


@dataclass(frozen=True, slots=True)
class JoystickParams:
    """The /joy input."""

    deadline: float = _p(0.5, 'Wall-clock time without a /joy message after which the '
                              'joystick is lost (neutral sticks, idle, full brakes)', 's',
                         0.01, 60.0)
    mapping_file: str = _p('', 'Joystick mapping YAML; empty = config/joystick.yaml',
                           read_only=True)
    qos_deadline: bool = _p(False, 'Also request a DDS deadline on /joy (deadline event); '
                                   'only publishers offering a deadline <= joystick.deadline '
                                   '(its start-up value) then match: joy_node offers none',
                            read_only=True)

    def __post_init__(self):
        """Check types and ranges."""
        validate(self, ConfigError, 'joystick')


@dataclass(frozen=True, slots=True)
class SimNodeConfig:
    """
    Every parameter of the simulator node, with its default.

    Attributes
    ----------
    aircraft : str
        Aircraft YAML file; empty for the default aircraft (read-only).
    physics_rate_hz : int
        Physics steps per simulated second (read-only) [Hz].
    rk4_substeps : int
        RK4 sub-steps per physics step (read-only).
    loop_rate_hz : int
        Ticks per simulated second; each tick integrates physics_rate_hz / loop_rate_hz
        physics steps and applies the commands received before it (read-only) [Hz].
    publish_rate_hz : int
        State publications per simulated second, <= loop_rate_hz (read-only) [Hz].
    aux_publish_rate_hz : int
        Publications per simulated second of odom, gear, surfaces, engines and wind,
        dividing publish_rate_hz, 0 = publish_rate_hz (read-only) [Hz]; state, outputs,
        command and /clock go at publish_rate_hz.
    executor : str
        'events' (rclpy.experimental.EventsExecutor) or 'single_threaded' (read-only).
    initial_condition : str
        'rest' or a trim case, used at start-up and by ~/reset.
    clock_mode : str
        'realtime', 'fast' or 'paused'.
    step_count : int
        Physics steps made by one ~/step call.
    output_dir : str
        Folder of the ~/linearize files.
    diagnostics_period : float
        Wall-clock period of /diagnostics [s].
    max_catchup : float
        Real-time lag [s] the loop catches up by integrating extra steps; a longer stall
        slips the schedule (counted).
    fast_lockstep : float
        In ``fast`` mode, the longest wall time [s] to wait after each publication for a
        surface command stamped after the previous publication (0: never wait). With a
        control-law node on ``use_sim_time`` this runs the loop in lockstep.
    trim, commands, joystick : TrimParams, CommandParams, JoystickParams
        Parameter groups (``trim.case``, ``commands.throttle_timeout``, ...).

    """

    aircraft: str = _p('', 'Aircraft YAML file; empty = the default aircraft', read_only=True)
    physics_rate_hz: int = _p(1000, 'Physics steps per simulated second', 'Hz', 10, 10000,
                              read_only=True)
    rk4_substeps: int = _p(1, 'RK4 sub-steps per physics step', '', 1, 100, read_only=True)
    loop_rate_hz: int = _p(100, 'Loop ticks per simulated second; commands take effect at '
                                'the next tick', 'Hz', 1, 10000, read_only=True)
    aux_publish_rate_hz: int = _p(0, 'Publications per simulated second of the topics no '
                                     'controller needs (odom, gear, surfaces, engines, wind); '
                                     'state, outputs, command and /clock go at '
                                     'publish_rate_hz; 0 = publish_rate_hz', 'Hz', 0, 10000,
                                  read_only=True)
    publish_rate_hz: int = _p(100, 'State publications per simulated second', 'Hz', 1, 10000,
                              read_only=True)
    executor: str = _p('events', 'rclpy executor: events (EventsExecutor) or single_threaded',
                       choices=EXECUTORS, read_only=True)
    scenario: str = _p('', 'Scenario (a name in config/scenarios or a YAML path): aircraft '
                           'overrides, airport, runway, wind, failures and events; loaded at '
                           'start-up and by ~/load_scenario; empty = none (calm, dry)')
    initial_condition: str = _p('rest', 'Initial condition of start-up and ~/reset: rest '
                                        '(brakes on, idle, at the threshold) or a trim case',
                                choices=INITIAL_CONDITIONS)
    clock_mode: str = _p('realtime', 'realtime (wall-clock paced), fast (as fast as '
                                     'possible, /clock) or paused (~/step)',
                         choices=CLOCK_MODES)
    step_count: int = _p(10, 'Physics steps per ~/step call', '', 1, 1000000)
    output_dir: str = _p('out/sim_node', 'Folder of the ~/linearize files (.npz, .mat)')
    diagnostics_period: float = _p(1.0, 'Wall-clock period of /diagnostics', 's', 0.05, 3600.0)
    max_catchup: float = _p(0.1, 'Real-time lag caught up by extra physics steps; a longer '
                                 'stall slips the schedule (counted in /diagnostics)', 's',
                            0.0, 10.0)
    fast_lockstep: float = _p(0.0, 'fast mode: after each publication wait (up to this '
                                   'wall time) for a /ground_sim/cmd/surfaces command stamped '
                                   'after the previous publication, so a controller in the '
                                   'loop keeps up; 0 = do not wait', 's', 0.0, 10.0)
    trim: TrimParams = _group(TrimParams)
    commands: CommandParams = _group(CommandParams)
    joystick: JoystickParams = _group(JoystickParams)

    def __post_init__(self):
        """Check every field, and the rates against each other."""
        validate(self, ConfigError)

    def consistency(self):
        """The loop rate divides the physics rate, the publication rate the loop rate."""
        if self.physics_rate_hz % self.loop_rate_hz:
            yield ('loop_rate_hz', f'physics_rate_hz ({self.physics_rate_hz}) must be a multiple '
                                   f'of loop_rate_hz ({self.loop_rate_hz})')
        if self.loop_rate_hz % self.publish_rate_hz:
            yield ('publish_rate_hz', f'loop_rate_hz ({self.loop_rate_hz}) must be a multiple of '
                                      f'publish_rate_hz ({self.publish_rate_hz})')
        if self.aux_publish_rate_hz and self.publish_rate_hz % self.aux_publish_rate_hz:
            yield ('aux_publish_rate_hz', f'publish_rate_hz ({self.publish_rate_hz}) must be a '
                                          f'multiple of aux_publish_rate_hz '
                                          f'({self.aux_publish_rate_hz})')

    @property
    def steps_per_tick(self):
        """Physics steps integrated per loop tick."""
        return self.physics_rate_hz // self.loop_rate_hz

    @property
    def ticks_per_publish(self):
        """Loop ticks per state publication."""
        return self.loop_rate_hz // self.publish_rate_hz

    @property
    def publishes_per_aux(self):
        """State publications per publication of the other topics."""
        return self.publish_rate_hz // (self.aux_publish_rate_hz or self.publish_rate_hz)


@dataclass(frozen=True, slots=True)
class ParamSpec:
    """
    One ROS parameter derived from a :class:`SimNodeConfig` field.

    Attributes
    ----------
    name : str
        Dotted parameter name.
    default : bool, int, float or str
        Default value; its Python type is the parameter type.
    doc : str
        Description, ending with the unit in brackets when there is one.
    range : tuple or None
        (lowest, highest) admissible value.
    choices : tuple or None
        Admissible strings.
    read_only : bool
        True when it cannot change at run time.

    """

    name: str
    default: object
    doc: str
    range: tuple = None
    choices: tuple = None
    read_only: bool = False


def parameter_specs(cfg=None):
    """
    List the ROS parameters of the node, in declaration order.

    Parameters
    ----------
    cfg : SimNodeConfig, optional
        Values to use as defaults (the dataclass defaults when None).

    Returns
    -------
    tuple of ParamSpec

    """
    cfg = SimNodeConfig() if cfg is None else cfg
    out = []
    for name, f in leaf_fields(SimNodeConfig):
        value = cfg
        for part in name.split('.'):
            value = getattr(value, part)
        m = f.metadata
        out.append(ParamSpec(name, value, describe(f), m['range'], m['choices'],
                             m['read_only']))
    return tuple(out)


def config_from_values(values, base=None):
    """
    Build a validated config from dotted parameter names and values.

    Parameters
    ----------
    values : dict
        Dotted name -> value; names left out keep the ``base`` value.
    base : SimNodeConfig, optional
        Starting point (the defaults when None).

    Returns
    -------
    SimNodeConfig

    Raises
    ------
    ConfigError
        On an unknown name or an invalid value.

    """
    base = SimNodeConfig() if base is None else base
    groups = {}
    top = {}
    problems = []
    known = {s.name for s in parameter_specs()}
    for name, value in values.items():
        if name not in known:
            problems.append((name, f'unknown parameter {name!r}'))
        elif '.' in name:
            g, leaf = name.split('.', 1)
            groups.setdefault(g, {})[leaf] = value
        else:
            top[name] = value
    for g, leaves in groups.items():
        try:
            top[g] = replace(getattr(base, g), **leaves)
        except SchemaError as exc:
            problems.extend(exc.problems)
    try:
        cfg = replace(base, **top)
    except SchemaError as exc:
        problems.extend(exc.problems)
    if problems:
        raise ConfigError(problems=problems)
    return cfg


def defaults_tree(cfg=None):
    """
    Return the parameters as the nested dict of a ``ros__parameters`` block.

    Parameters
    ----------
    cfg : SimNodeConfig, optional
        Values (the defaults when None).

    Returns
    -------
    dict

    """
    cfg = SimNodeConfig() if cfg is None else cfg

    def tree(obj):
        return {f.name: tree(getattr(obj, f.name)) if is_dataclass(getattr(obj, f.name))
                else getattr(obj, f.name) for f in fields(obj)}

    return tree(cfg)


def flatten(tree, prefix=''):
    """
    Flatten a nested parameter dict into dotted names.

    Parameters
    ----------
    tree : dict
        Nested ``ros__parameters`` dict.
    prefix : str
        Prefix of the names.

    Returns
    -------
    dict
        Dotted name -> value.

    """
    out = {}
    for k, v in tree.items():
        if isinstance(v, dict):
            out.update(flatten(v, prefix + k + '.'))
        else:
            out[prefix + k] = v
    return out


def load_params_file(path=None, node_name='ground_sim'):
    """
    Read the parameters of a ROS parameter file into dotted names.

    Parameters
    ----------
    path : str, optional
        ``--params-file`` YAML; ``config/sim.yaml`` when None.
    node_name : str
        Node whose block is read besides the ``/**`` wildcard (which comes first).

    Returns
    -------
    dict
        Dotted name -> value.

    Raises
    ------
    ConfigError
        A missing or unreadable file, or invalid YAML: one line with the file name (and
        the line and column).

    """
    data = load_yaml(path or config_path('sim.yaml'), ConfigError)
    out = {}
    for key in ('/**', node_name, '/' + node_name):
        block = (data or {}).get(key)
        if block is not None:
            out.update(flatten(block.get('ros__parameters', {})))
    return out
