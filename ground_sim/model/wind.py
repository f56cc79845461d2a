"""
Wind near the ground: the logarithmic mean-wind shear, Dryden and von Karman low-altitude
turbulence, and discrete 1-cos gusts (MIL-F-8785C Section 3.7; MIL-HDBK-1797 Appendix A).

Mean wind. ``W(h) = W20 ln(h / z0) / ln(20 ft / z0)`` (MIL-F-8785C 3.7.3.3 / MIL-HDBK-1797
Eq. for the wind shear below 1000 ft), with ``W20`` the wind speed at 20 ft [m/s] and ``z0``
the surface roughness length: 0.15 ft for Category C (terminal) flight phases, 2.0 ft otherwise;
zero at and below ``z0``.

Turbulence (below 1000 ft, MIL-F-8785C 3.7.3.2 with ``h`` in ft): ``L_w = h``,
``L_u = L_v = h / (0.177 + 0.000823 h)^1.2``, ``sigma_w = 0.1 W20``,
``sigma_u / sigma_w = sigma_v / sigma_w = 1 / (0.177 + 0.000823 h)^0.4``; W20 = 15 / 30 / 45 kt for
light / moderate / severe turbulence. The one-sided spatial spectra [(m/s)^2 / (rad/m)], with
``x = L Omega``, are

- Dryden: ``Phi_u = sigma_u^2 (2 L_u / pi) / (1 + x^2)``,
  ``Phi_v = sigma_v^2 (L_v / pi) (1 + 3 x^2) / (1 + x^2)^2`` (and ``w`` with ``L_w``);
- von Karman: ``Phi_u = sigma_u^2 (2 L_u / pi) / (1 + (1.339 x)^2)^(5/6)``,
  ``Phi_v = sigma_v^2 (L_v / pi) (1 + 8/3 (1.339 x)^2) / (1 + (1.339 x)^2)^(11/6)``;
- rates (both models): ``Phi_p = (sigma_w^2 / L_w) 0.8 (pi L_w / (4 b))^(1/3)
  / (1 + (4 b Omega / pi)^2)``, ``q_g = -p / (1 + (4 b / pi) p) w_g`` and
  ``r_g = p / (1 + (3 b / pi) p) v_g`` with ``p = d/ds`` along the flight path (the ``s / V``
  of the temporal forms). Signs for body FRD with the air-relative rates ``p - p_g``,
  ``q - q_g``, ``r - r_g``: a downward gust growing towards the nose (``dw_g/ds > 0``) meets
  the tail like a nose-up pitch rate (Etkin, Dynamics of Atmospheric Flight, 1972, 13.6).

The turbulence is a frozen field that the aircraft flies through (Taylor's hypothesis): the
forming filters are integrated in distance through the air, ``ds = V dt``, so that they freeze
when the aircraft stops and stay exact for any speed and step. Each filter is a cascade of
first-order lags in the distance normalized by its scale length: the first is driven by white
noise and advanced exactly (an Ornstein-Uhlenbeck step), the others by a first-order hold of
the one before. Dryden's filters are its exact rational spectra; von Karman's are the rational
approximations of MIL-HDBK-1797 (Simulink's "Von Karman Wind Turbulence Model"), within 3 %
of the exact spectrum up to ``L Omega = 10``, 20 % low at 30 and 45 % low at 100 (scales
shorter than the airframe). Components are along the horizontal flight path (``u``,
forward), to its right (``v``) and down (``w``); the scale lengths are held at their 10 ft
values below 10 ft.

Discrete gust: ``U(s) = A / 2 (1 - cos(2 pi s / d))`` for ``0 <= s <= d`` of distance through the
air from its start, zero elsewhere (the full 1-cos shape of CS/14 CFR 25.341; MIL-F-8785C
3.7.4's ramp-and-hold variant is ``shape='ramp'``).
"""

import math

import numpy as np

from ground_sim.model._jit import jit
from ground_sim.units import FT
from ground_sim.units import KT

Z0_CATEGORY_C = 0.15 * FT      # [m] roughness length, terminal flight phases
Z0_OTHER = 2.0 * FT            # [m] roughness length, other phases
H_REF = 20.0 * FT              # [m] reference height of W20
H_MIN_TURB = 10.0 * FT         # [m] scale lengths held below this height
H_MAX_LOW = 1000.0 * FT        # [m] top of the low-altitude model
#: W20 [m/s] of the MIL-F-8785C intensities
INTENSITY_W20 = {'light': 15.0 * KT, 'moderate': 30.0 * KT, 'severe': 45.0 * KT}
MODELS = ('dryden', 'von_karman')
N_TURB = 4                     # outputs: u_g, v_g, w_g [m/s], p_g [rad/s]
N_STATE = 12                   # filter states: 3 + 3 + 3 (u, v, w) + 1 (p) + 2 (q, r lags)


def log_shear(h, w20, z0=Z0_CATEGORY_C):
    """
    Mean wind speed [m/s] at height ``h`` [m] above the ground for ``w20`` [m/s] at 20 ft.

    MIL-F-8785C / MIL-HDBK-1797 logarithmic profile with roughness length ``z0`` [m]; zero at
    and below ``z0``.

    """
    if h <= z0:
        return 0.0
    return w20 * math.log(h / z0) / math.log(H_REF / z0)


def low_altitude_scales(h, w20):
    """
    MIL-F-8785C low-altitude turbulence scales at height ``h`` [m] for ``w20`` [m/s].

    Returns (sigma_u, sigma_v, sigma_w [m/s], L_u, L_v, L_w [m]); ``h`` is clamped to
    [10 ft, 1000 ft].

    """
    hf = min(max(h, H_MIN_TURB), H_MAX_LOW) / FT
    k = 0.177 + 0.000823 * hf
    sigma_w = 0.1 * w20
    sigma_uv = sigma_w / k ** 0.4
    l_uv = hf / k ** 1.2 * FT
    return sigma_uv, sigma_uv, sigma_w, l_uv, l_uv, hf * FT


def spectrum(model, axis, omega, sigma, length):
    """
    One-sided spatial spectrum [(m/s)^2 / (rad/m)] of MIL-F-8785C at ``omega`` [rad/m].

    ``model`` 'dryden' or 'von_karman'; ``axis`` 'u' (longitudinal form) or 'v'/'w' (lateral
    form); ``sigma`` [m/s], ``length`` [m]. Integrates to ``sigma^2`` over [0, inf).

    """
    x = np.asarray(omega, dtype=float) * length
    if model == 'dryden':
        if axis == 'u':
            return sigma ** 2 * 2.0 * length / math.pi / (1.0 + x ** 2)
        return sigma ** 2 * length / math.pi * (1.0 + 3.0 * x ** 2) / (1.0 + x ** 2) ** 2
    if model == 'von_karman':
        y = (1.339 * x) ** 2
        if axis == 'u':
            return sigma ** 2 * 2.0 * length / math.pi / (1.0 + y) ** (5.0 / 6.0)
        return sigma ** 2 * length / math.pi * (1.0 + 8.0 / 3.0 * y) / (1.0 + y) ** (11.0 / 6.0)
    raise ValueError(f'unknown turbulence model {model!r}; expected one of {MODELS}')


def roll_rate_spectrum(omega, sigma_w, l_w, span):
    """One-sided spectrum of the gust roll rate p_g [(rad/s)^2 / (rad/m)] (MIL-F-8785C)."""
    om = np.asarray(omega, dtype=float)
    return (sigma_w ** 2 / l_w * 0.8 * (math.pi * l_w / (4.0 * span)) ** (1.0 / 3.0)
            / (1.0 + (4.0 * span * om / math.pi) ** 2))


def _cascade(num, den):
    """
    Lag time constants and output weights of ``num(p) / den(p)`` as a cascade of lags.

    ``den`` (ascending coefficients, ``den[0] = 1``) must have real negative roots; the output
    is ``sum_k c_k z_k`` with ``z_k`` the k-th lag of the chain driven by unit white noise.
    Returns (taus (3,), c (3,)) padded with unit lags of zero weight.

    """
    roots = np.roots(den[::-1])
    assert np.all(np.abs(roots.imag) < 1e-12) and np.all(roots.real < 0.0)
    taus = np.sort(-1.0 / roots.real)[::-1]
    n = len(taus)
    # sum_k c_k prod_{i>k} (1 + tau_i p) = num(p): one equation per power of p
    mat = np.zeros((n, n))
    for k in range(n):
        poly = np.array([1.0])
        for i in range(k + 1, n):
            poly = np.convolve(poly, [1.0, taus[i]])
        mat[:len(poly), k] = poly
    rhs = np.zeros(n)
    rhs[:len(num)] = num
    c = np.linalg.solve(mat, rhs)
    out_t = np.ones(3)
    out_c = np.zeros(3)
    out_t[:n] = taus
    out_c[:n] = c
    return out_t, out_c


_S3 = math.sqrt(3.0)
#: per model: (taus, weights) of the longitudinal and lateral forming filters in the distance
#: normalized by the scale length, for unit white noise in that distance (gain sigma applied
#: at run time): |H|^2 = pi Phi / (sigma^2 L)
FILTERS = {
    'dryden': (_cascade([math.sqrt(2.0)], [1.0, 1.0]),
               _cascade([1.0, _S3], [1.0, 2.0, 1.0])),
    'von_karman': (_cascade([math.sqrt(2.0), 0.25 * math.sqrt(2.0)], [1.0, 1.357, 0.1987]),
                   _cascade([1.0, 2.7478, 0.3398], [1.0, 2.9958, 1.9754, 0.1539])),
}


def filter_table(model):
    """(taus (3, 3), weights (3, 3)): the u, v, w filters of ``model`` as arrays."""
    if model not in FILTERS:
        raise ValueError(f'unknown turbulence model {model!r}; expected one of {MODELS}')
    lon, lat = FILTERS[model]
    taus = np.array([lon[0], lat[0], lat[0]])
    weights = np.array([lon[1], lat[1], lat[1]])
    return taus, weights


@jit
def _lag_chain(z, k0, taus, deta, xi):
    """Advance the 3 lags z[k0:k0+3] by ``deta`` (normalized distance); return nothing."""
    a = math.exp(-deta / taus[0])
    z_in_old = z[k0]
    z[k0] = a * z[k0] + math.sqrt(0.5 / taus[0] * (1.0 - a * a)) * xi
    z_in_new = z[k0]
    for i in range(1, 3):
        a = math.exp(-deta / taus[i])
        h = deta / taus[i]
        old = z[k0 + i]
        # first-order hold of the input over the step (exact for a linear input)
        frac = 1.0 - (1.0 - a) / h if h > 1e-12 else 0.5 * h
        z[k0 + i] = a * old + (1.0 - a) * z_in_old + frac * (z_in_new - z_in_old)
        z_in_old = old
        z_in_new = z[k0 + i]


@jit
def _lag(z_old, u_old, u_new, h):
    """One first-order-hold step of a unit lag by ``h`` time constants."""
    a = math.exp(-h)
    frac = 1.0 - (1.0 - a) / h if h > 1e-12 else 0.5 * h
    return a * z_old + (1.0 - a) * u_old + frac * (u_new - u_old)


@jit
def turbulence_step(z, out, taus, weights, ds, sigma_u, sigma_v, sigma_w, l_u, l_v, l_w,
                    span, xi):
    """
    Advance the turbulence filters by ``ds`` [m] of air distance and write the gusts.

    Parameters
    ----------
    z : ndarray (N_STATE,)
        Filter states (updated in place); zeros to start from calm.
    out : ndarray (6,)
        Written: u_g, v_g, w_g [m/s], p_g, q_g, r_g [rad/s].
    taus, weights : ndarray (3, 3)
        :func:`filter_table` of the model.
    ds : float
        Distance flown through the air during the step [m] (>= 0).
    sigma_u, sigma_v, sigma_w, l_u, l_v, l_w : float
        Intensities [m/s] and scale lengths [m] (:func:`low_altitude_scales`).
    span : float
        Wing span [m] (gust rates).
    xi : ndarray (4,)
        Independent standard normal numbers for the u, v, w and p noises of this step.

    """
    old_w = out[2]
    old_v = out[1]
    sig = (sigma_u, sigma_v, sigma_w)
    ln = (l_u, l_v, l_w)
    for ax in range(3):
        _lag_chain(z, 3 * ax, taus[ax], ds / ln[ax], xi[ax])
        out[ax] = sig[ax] * (weights[ax, 0] * z[3 * ax] + weights[ax, 1] * z[3 * ax + 1]
                             + weights[ax, 2] * z[3 * ax + 2])
    # roll rate: one lag of distance constant 4 b / pi, gain from Phi_p (normalized by L_w)
    tau_p = 4.0 * span / math.pi / l_w
    a = math.exp(-ds / l_w / tau_p)
    z[9] = a * z[9] + math.sqrt(0.5 / tau_p * (1.0 - a * a)) * xi[3]
    g_p = sigma_w * math.sqrt(0.8 * math.pi * (math.pi * l_w / (4.0 * span)) ** (1.0 / 3.0)) / l_w
    out[3] = g_p * z[9]
    # pitch and yaw rates: p / (1 + c p) w_g = (w_g - lag_c(w_g)) / c
    c_q = 4.0 * span / math.pi
    c_r = 3.0 * span / math.pi
    z[10] = _lag(z[10], old_w, out[2], ds / c_q)
    z[11] = _lag(z[11], old_v, out[1], ds / c_r)
    out[4] = -(out[2] - z[10]) / c_q
    out[5] = (out[1] - z[11]) / c_r


class Turbulence:
    """
    Low-altitude turbulence along a flight, reproducible from its seed.

    Parameters
    ----------
    model : str
        'dryden' or 'von_karman'.
    w20 : float
        Wind speed at 20 ft that sets the intensity [m/s] (``INTENSITY_W20``).
    span : float
        Wing span [m].
    seed : int or sequence of int
        Seed of the noise (``numpy.random.SeedSequence``); the same seed gives the same gusts.

    """

    def __init__(self, model, w20, span, seed=0):
        self.taus, self.weights = filter_table(model)
        if not (w20 >= 0.0 and math.isfinite(w20)):
            raise ValueError(f'w20 must be a finite speed >= 0 m/s, got {w20}')
        if not span > 0.0:
            raise ValueError(f'span must be > 0 m, got {span}')
        self.model = model
        self.w20 = float(w20)
        self.span = float(span)
        self.seed = seed
        self.reset()

    def reset(self):
        """Back to calm filters and the start of the noise sequence."""
        self.z = np.zeros(N_STATE)
        self.out = np.zeros(6)
        self.rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(self.seed)))

    def step(self, ds, h):
        """
        Advance by ``ds`` [m] of air distance at height ``h`` [m]; return the gust vector.

        Returns a view of (u_g, v_g, w_g [m/s], p_g, q_g, r_g [rad/s]); copy it to keep it.

        """
        if not (ds >= 0.0 and math.isfinite(ds)):
            raise ValueError(f'ds must be a finite distance >= 0 m, got {ds}')
        su, sv, sw, lu, lv, lw = low_altitude_scales(h, self.w20)
        turbulence_step(self.z, self.out, self.taus, self.weights, ds, su, sv, sw, lu, lv, lw,
                        self.span, self.rng.standard_normal(4))
        return self.out

    def run(self, ds, h, n):
        """
        ``n`` steps of constant ``ds`` [m] at height ``h`` [m]: array (n, 6) of the gusts.

        The same numbers as ``n`` calls of :meth:`step` (one compiled loop).

        """
        su, sv, sw, lu, lv, lw = low_altitude_scales(h, self.w20)
        xi = self.rng.standard_normal((int(n), 4))
        out = np.empty((int(n), 6))
        _run(self.z, self.out, out, self.taus, self.weights, float(ds), su, sv, sw, lu, lv, lw,
             self.span, xi)
        return out


@jit
def _run(z, last, out, taus, weights, ds, su, sv, sw, lu, lv, lw, span, xi):
    for i in range(xi.shape[0]):
        turbulence_step(z, last, taus, weights, ds, su, sv, sw, lu, lv, lw, span, xi[i])
        out[i, :] = last


def one_minus_cosine(s, amplitude, length, shape='full'):
    """
    Discrete gust speed [m/s] at distance ``s`` [m] from its start (``length`` [m]).

    ``shape='full'``: ``A/2 (1 - cos(2 pi s / d))`` over ``0 <= s <= d``, zero elsewhere;
    ``shape='ramp'``: MIL-F-8785C 3.7.4, ``A/2 (1 - cos(pi s / d))`` up to ``d``, then ``A``.

    """
    if not length > 0.0:
        raise ValueError(f'gust length must be > 0 m, got {length}')
    if shape not in ('full', 'ramp'):
        raise ValueError(f"unknown gust shape {shape!r}; expected 'full' or 'ramp'")
    return gust_shape(s, amplitude, length, shape == 'ramp')


def gust_shape(s, amplitude, length, ramp):
    """
    :func:`one_minus_cosine` without its checks (``ramp``: shape 'ramp'); plain float
    arithmetic that the batch engine compiles. ``s``, ``length`` [m], ``amplitude`` [m/s].
    """
    if s < 0.0:
        return 0.0
    if not ramp:
        return 0.5 * amplitude * (1.0 - math.cos(2.0 * math.pi * s / length)) if s <= length \
            else 0.0
    return 0.5 * amplitude * (1.0 - math.cos(math.pi * s / length)) if s <= length \
        else amplitude
