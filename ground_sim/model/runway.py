"""
Runway surface condition: braking friction on wet, grooved and contaminated runways,
hydroplaning, and the drag of a loose contaminant.

Wet, smooth (14 CFR / CS 25.109(c)(1)): the maximum tire-to-ground braking coefficient for a
ground speed ``x = V / 100 kt`` and tire pressure ``p``::

    p =  50 psi: mu = -0.0350 x^3 + 0.306 x^2 - 0.851 x + 0.883
    p = 100 psi: mu = -0.0437 x^3 + 0.320 x^2 - 0.805 x + 0.804
    p = 200 psi: mu = -0.0331 x^3 + 0.252 x^2 - 0.658 x + 0.692
    p = 300 psi: mu = -0.0401 x^3 + 0.263 x^2 - 0.611 x + 0.614

linear in pressure between the rows (held at 50 / 300 psi outside them), times the antiskid
efficiency of 25.109(c)(2): on-off 0.30, quasi-modulating 0.50, fully modulating 0.80.
The rule prints the rows as an image; these coefficients are those of the amendment 25-92
preamble (63 FR 8318, 18 Feb 1998) as collected in ``doc/aircraft_data.md`` 11.6.
Grooved or porous-friction-course wet runways: 70 % of the dry braking coefficient (25.109(d)).

Contaminated (EASA AMC 25.1591), loose contaminant deeper than 3 mm: displacement drag per
tire ``D = C_D 0.5 rho_c V^2 w d`` (tire width ``w``, depth ``d``, ``C_D`` about 0.75,
``rho_c`` from the specific gravity: water 1.0, slush 0.85, wet snow 0.5, dry snow 0.2), held
at its value at the hydroplaning speed above it (the AMC allows a reduction: not taken, which
is conservative for the accelerate-go); hydroplaning onset ``V_P = 9 sqrt(p)`` kt for a rotating
tire and ``7.7 sqrt(p)`` kt for a non-rotating one (``p`` in psi); effective braking
coefficient on standing water and slush ``-0.0632 x^3 + 0.2683 x^2 - 0.4321 x + 0.3485`` below
``V_P`` and 0.05 above it; compacted snow 0.20, ice 0.05. Spray-impingement drag is
aircraft-specific (it needs test data) and is not modelled. Speeds in m/s and pressures in Pa
inside; the rule's kt and psi only in the formulas above.
"""

import math

import numpy as np

from ground_sim.model._jit import jit
from ground_sim.units import KT
from ground_sim.units import PSI

#: surface names; the compiled model takes the index (``SURFACES.index(name)``)
SURFACES = ('dry', 'wet', 'grooved_wet', 'standing_water', 'slush', 'wet_snow', 'dry_snow',
            'compacted_snow', 'ice')
DRY, WET, GROOVED_WET, STANDING_WATER, SLUSH, WET_SNOW, DRY_SNOW, COMPACTED_SNOW, ICE = range(9)
#: specific gravity [-] of the loose contaminants, by surface index (0 = solid surface)
SPECIFIC_GRAVITY = np.array([0.0, 0.0, 0.0, 1.0, 0.85, 0.5, 0.2, 0.0, 0.0])
LOOSE = {name: float(SPECIFIC_GRAVITY[i]) for i, name in enumerate(SURFACES)
         if SPECIFIC_GRAVITY[i] > 0.0}
ANTISKID = {'on_off': 0.30, 'quasi_modulating': 0.50, 'fully_modulating': 0.80}
#: 25.109(c)(1) rows: pressure [psi], then (a3, a2, a1, a0) of mu(x), x = V / 100 kt
WET_PRESSURES = np.array([50.0, 100.0, 200.0, 300.0])
WET_COEFFS = np.array([
    [-0.0350, 0.306, -0.851, 0.883],
    [-0.0437, 0.320, -0.805, 0.804],
    [-0.0331, 0.252, -0.658, 0.692],
    [-0.0401, 0.263, -0.611, 0.614],
])
GROOVED_FRACTION = 0.70       # [-] of dry, 25.109(d)
CONTAMINATED = np.array([-0.0632, 0.2683, -0.4321, 0.3485])   # AMC 25.1591, x = V / 100 kt
MU_HYDROPLANING = 0.05        # [-] above V_P, AMC 25.1591
MU_SNOW = 0.20                # [-] compacted (and loose) snow, AMC 25.1591
MU_ICE = 0.05                 # [-] AMC 25.1591
DISPLACEMENT_CD = 0.75        # [-] AMC 25.1591
RHO_WATER = 1000.0            # [kg/m^3]


@jit
def _cubic(c, x):
    return ((c[0] * x + c[1]) * x + c[2]) * x + c[3]


@jit
def wet_mu_max(v_ground, tire_pressure):
    """
    25.109(c)(1) maximum braking coefficient [-] on a smooth wet runway.

    ``v_ground`` ground speed [m/s] (clamped to [0, 200 kt], the polynomials' range);
    ``tire_pressure`` [Pa] (held within [50, 300] psi).

    """
    x = min(max(v_ground, 0.0), 200.0 * KT) / (100.0 * KT)
    p = min(max(tire_pressure / PSI, WET_PRESSURES[0]), WET_PRESSURES[-1])
    k = 0
    while k < 2 and p > WET_PRESSURES[k + 1]:
        k += 1
    w = (p - WET_PRESSURES[k]) / (WET_PRESSURES[k + 1] - WET_PRESSURES[k])
    return (1.0 - w) * _cubic(WET_COEFFS[k], x) + w * _cubic(WET_COEFFS[k + 1], x)


@jit
def hydroplaning_speed(tire_pressure, rotating=True):
    """Hydroplaning onset ground speed [m/s]: 9 sqrt(p) kt rotating, 7.7 sqrt(p) kt locked."""
    return (9.0 if rotating else 7.7) * math.sqrt(tire_pressure / PSI) * KT


@jit
def braking_mu(surface, v_ground, mu_dry, tire_pressure, antiskid):
    """
    Maximum available braking coefficient [-] of a surface at ground speed ``v_ground`` [m/s].

    ``surface`` an index of :data:`SURFACES`; ``mu_dry`` the aircraft's dry braking coefficient
    [-] (with its own antiskid); ``tire_pressure`` [Pa]; ``antiskid`` the 25.109(c)(2)
    efficiency [-] (:data:`ANTISKID`, used on smooth wet runways). Never above ``mu_dry``;
    a surface index out of range is taken as dry.

    """
    v = abs(v_ground)
    if surface == WET:
        mu = wet_mu_max(v, tire_pressure) * antiskid
    elif surface == GROOVED_WET:
        mu = GROOVED_FRACTION * mu_dry
    elif surface == STANDING_WATER or surface == SLUSH:
        if v >= hydroplaning_speed(tire_pressure, True):
            mu = MU_HYDROPLANING
        else:
            mu = _cubic(CONTAMINATED, v / (100.0 * KT))
    elif surface == WET_SNOW or surface == DRY_SNOW or surface == COMPACTED_SNOW:
        mu = MU_SNOW
    elif surface == ICE:
        mu = MU_ICE
    else:
        mu = mu_dry
    return min(mu, mu_dry)


@jit
def displacement_drag(surface, depth, v_ground, tire_width, tire_pressure):
    """
    Contaminant displacement drag of one tire [N] (AMC 25.1591), zero on a solid surface.

    ``surface`` an index of :data:`SURFACES`; ``depth`` of the loose contaminant [m]
    (ignored below 3 mm); ``v_ground`` [m/s]; ``tire_width`` [m]; ``tire_pressure`` [Pa];
    held at its hydroplaning-speed value above that speed.

    """
    if surface < 0 or surface >= SPECIFIC_GRAVITY.shape[0] or depth < 3e-3:
        return 0.0
    sg = SPECIFIC_GRAVITY[surface]
    if sg == 0.0:
        return 0.0
    v = min(abs(v_ground), hydroplaning_speed(tire_pressure, True))
    return DISPLACEMENT_CD * 0.5 * sg * RHO_WATER * v * v * tire_width * depth


def surface_index(name):
    """Index of a surface name in :data:`SURFACES`; ValueError naming the choices."""
    if name not in SURFACES:
        raise ValueError(f'unknown runway surface {name!r}; expected one of {", ".join(SURFACES)}')
    return SURFACES.index(name)
