"""
State, input, lag-state and output names of the model (paper Eq. 13), with units.

The rigid-body state ``X`` and the input ``U`` follow the paper's order exactly::

    X = [p q r x_e y_e z_e phi theta psi u_b v_b w_b]
    U = [brake_l brake_r delta_e delta_ih delta_a delta_r throttle_r throttle_l]

Body axes FRD, earth axes NED (origin at the runway threshold, x_e along the runway),
Euler angles 3-2-1, SI units and radians.  The actuator and engine lag states ``L`` are
kept apart from the 12 rigid-body states: the simulator integrates the concatenation
``[X, L]`` but trim and linearization speak of ``X`` and ``U``.
"""

from enum import IntEnum


class X(IntEnum):
    """Index of the 12 rigid-body states (paper Eq. 13)."""

    P = 0        # roll rate [rad/s]
    Q = 1        # pitch rate [rad/s]
    R = 2        # yaw rate [rad/s]
    X_E = 3      # north / along-runway position [m]
    Y_E = 4      # east position [m]
    Z_E = 5      # down position [m] (negative above the runway)
    PHI = 6      # roll angle [rad]
    THETA = 7    # pitch angle [rad]
    PSI = 8      # heading [rad]
    U_B = 9      # body x velocity [m/s]
    V_B = 10     # body y velocity [m/s]
    W_B = 11     # body z velocity [m/s]


class U(IntEnum):
    """Index of the 8 inputs (paper Eq. 13)."""

    BRAKE_L = 0      # left brake [0..1]
    BRAKE_R = 1      # right brake [0..1]
    DELTA_E = 2      # elevator [rad], > 0 trailing edge down (nose down)
    DELTA_IH = 3     # horizontal stabilizer [rad], > 0 leading edge up (nose down)
    DELTA_A = 4      # aileron [rad], > 0 right wing down
    DELTA_R = 5      # rudder [rad], > 0 trailing edge left (nose left); also steers the nose wheel
    THROTTLE_R = 6   # right throttle [0..1]
    THROTTLE_L = 7   # left throttle [0..1]


class L(IntEnum):
    """Index of the lag states (actuator positions and engine thrust fractions)."""

    DELTA_E = 0      # elevator position [rad]
    DELTA_IH = 1     # stabilizer position [rad]
    DELTA_A = 2      # aileron position [rad]
    DELTA_R = 3      # rudder position [rad]
    THRUST_R = 4     # right engine thrust fraction of the rating at the current Mach [-]
    THRUST_L = 5     # left engine thrust fraction [-]


class Y(IntEnum):
    """Index of the derived outputs (see ``ground_sim.model.equations_of_motion.outputs``)."""

    ALPHA = 0           # angle of attack [rad]
    BETA = 1            # sideslip [rad]
    V_TRUE = 2          # true airspeed [m/s]
    V_CAL = 3           # calibrated airspeed [m/s]
    H_CG = 4            # CG height above the runway [m]
    TAIL_CLEARANCE = 5  # tail contact point height above the runway [m] (<= 0: strike)
    NZ = 6              # normal load factor, body -z specific force / g [-]
    NX = 7              # longitudinal load factor [-]
    GAMMA = 8           # flight-path angle [rad]
    GROUND_SPEED = 9    # [m/s]
    H_GEAR = 10         # lowest wheel height above the runway [m]
    CL = 11             # total lift coefficient [-]
    CD = 12             # total drag coefficient [-]
    CM = 13             # pitching-moment coefficient about the CG [-]
    LOAD_NOSE = 14      # nose gear normal load [N]
    LOAD_LEFT = 15      # left main gear normal load [N]
    LOAD_RIGHT = 16     # right main gear normal load [N]
    STROKE_NOSE = 17    # strut stroke from full extension [m]
    STROKE_LEFT = 18
    STROKE_RIGHT = 19
    STROKE_RATE_NOSE = 20  # [m/s], > 0 compressing
    STROKE_RATE_LEFT = 21
    STROKE_RATE_RIGHT = 22
    STRUT_FORCE_NOSE = 23  # force along the strut [N]
    STRUT_FORCE_LEFT = 24
    STRUT_FORCE_RIGHT = 25
    WOW_NOSE = 26       # weight on wheels 0/1
    WOW_LEFT = 27
    WOW_RIGHT = 28
    TAIL_STRIKE = 29    # 1 when the tail touches the runway
    THRUST_R = 30       # right engine thrust [N]
    THRUST_L = 31       # left engine thrust [N]
    MACH = 32           # [-]
    QBAR = 33           # dynamic pressure [Pa]
    CLEARANCE_NOSE = 34   # unloaded wheel height at full strut extension [m]; < 0: contact
    CLEARANCE_LEFT = 35
    CLEARANCE_RIGHT = 36


def _labels(enum):
    return tuple(m.name.lower() for m in enum)


STATE_NAMES = _labels(X)
INPUT_NAMES = _labels(U)
LAG_NAMES = _labels(L)
OUTPUT_NAMES = _labels(Y)

STATE_UNITS = ('rad/s', 'rad/s', 'rad/s', 'm', 'm', 'm', 'rad', 'rad', 'rad', 'm/s', 'm/s', 'm/s')
INPUT_UNITS = ('1', '1', 'rad', 'rad', 'rad', 'rad', '1', '1')
LAG_UNITS = ('rad', 'rad', 'rad', 'rad', '1', '1')
OUTPUT_UNITS = ('rad', 'rad', 'm/s', 'm/s', 'm', 'm', '1', '1', 'rad', 'm/s', 'm', '1', '1', '1',
                'N', 'N', 'N', 'm', 'm', 'm', 'm/s', 'm/s', 'm/s', 'N', 'N', 'N',
                '1', '1', '1', '1', 'N', 'N', '1', 'Pa', 'm', 'm', 'm')

GEAR_NAMES = ('nose', 'left_main', 'right_main')

N_X = len(X)
N_U = len(U)
N_L = len(L)
N_Y = len(Y)

assert len(STATE_UNITS) == N_X and len(INPUT_UNITS) == N_U
assert len(LAG_UNITS) == N_L and len(OUTPUT_UNITS) == N_Y
