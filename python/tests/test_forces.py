"""relay's force models beyond J2 against heyoka and DE421."""

import numpy as np
import pytest

import relay


# The force models beyond J2 against an independent integration: heyoka's Taylor method
# at tol 1e-15 on the same equations, written here from their closed forms (the zonal
# potential's Legendre polynomials, drag in the rotating atmosphere), with the Moon and
# Sun from JPL's DE421 (jplephem), fitted by polynomials in time over the arc. relay's
# own series differ from DE421 by about 1 km (Moon) and 10 km (Sun), which moves these
# orbits by micrometres.
FORCE_MODEL = """
set mu 398600.4418 km^3/s^2
set gravity zonal 6
set drag exponential {{ rho0: 3.725e-12 kg/m^3, h0: 400 km, scale: 58.515 km }}
set third_body moon, sun
set epoch 2031-03-20T12:00:00 TT
station S1 {{ a: {a_km} km, i: 51.6 deg, raan: 20 deg, u: 10 deg, mass: 1000 kg, ballistic: 0.022 m^2/kg }}
station S2 {{ a: 20000 km, mass: 1000 kg }}
station S3 {{ a: 21000 km, u: 170 deg, mass: 1000 kg }}
payload P {{ mass: 10 kg, at: S2 }}
eject P to S3 after {wait_s} s tof 20000 s
simulate
"""

J_EGM2008 = [0.0, 0.0, 1.08262668e-3, -2.53241051856772e-6, -1.61989759991697e-6,
             -2.27753590730836e-7, 5.40666576283813e-7]


def _de421_fit(body, jd0, span_s, degree=20):
    """The geocentric position of the Moon or Sun from DE421 as Chebyshev series in
    s = 2 t / span - 1, km."""
    de421 = pytest.importorskip("de421")
    from jplephem.ephem import Ephemeris
    e = Ephemeris(de421)
    k = np.arange(degree + 1)
    s = np.cos(np.pi * (k + 0.5) / (degree + 1))
    jd = jd0 + (s + 1.0) / 2.0 * span_s / 86400.0
    moon = e.position("moon", jd)
    if body == "moon":
        p = moon
    else:
        earth = e.position("earthmoon", jd) - moon / (1.0 + e.EMRAT)
        p = e.position("sun", jd) - earth
    return [np.polynomial.chebyshev.Chebyshev.fit(s, p[i], degree).convert(kind=np.polynomial.Polynomial).coef for i in range(3)]


def _heyoka_truth(state0, span_s, jd0):
    hy = pytest.importorskip("heyoka")
    mu, R, w = 398600.4418, 6378.137, 7.292115e-5
    x, y, z, vx, vy, vz = hy.make_vars("x", "y", "z", "vx", "vy", "vz")
    r = hy.sqrt(x**2 + y**2 + z**2)
    u = z / r
    p_prev, p, zonal = 1.0, u, 0.0
    for n in range(2, 7):
        p_prev, p = p, ((2 * n - 1) * u * p - (n - 1) * p_prev) / n
        zonal = zonal + J_EGM2008[n] * (R / r) ** n * p
    U = mu / r * (1.0 - zonal)
    acc = [hy.diff(U, c) for c in (x, y, z)]
    # Drag: one exponential layer, the atmosphere turning with the Earth.
    rho_b = 3.725e-12 * 0.022 * 1e3 * hy.exp(-(r - R - 400.0) / 58.515)
    vr = [vx + w * y, vy - w * x, vz]
    speed = hy.sqrt(vr[0] ** 2 + vr[1] ** 2 + vr[2] ** 2)
    acc = [a - 0.5 * rho_b * speed * v for a, v in zip(acc, vr)]
    s = 2.0 * hy.time / span_s - 1.0
    for body, mu_b in (("moon", 4902.800066), ("sun", 1.32712440018e11)):
        coefs = _de421_fit(body, jd0, span_s)
        pos = []
        for c in coefs:
            h = float(c[-1])
            for k in reversed(c[:-1]):
                h = h * s + float(k)
            pos.append(h)
        d = [pos[0] - x, pos[1] - y, pos[2] - z]
        d3 = (d[0] ** 2 + d[1] ** 2 + d[2] ** 2) ** 1.5
        b3 = (pos[0] ** 2 + pos[1] ** 2 + pos[2] ** 2) ** 1.5
        acc = [a + mu_b * (di / d3 - bi / b3) for a, di, bi in zip(acc, d, pos)]
    sys = [(x, vx), (y, vy), (z, vz), (vx, acc[0]), (vy, acc[1]), (vz, acc[2])]
    ta = hy.taylor_adaptive(sys, list(state0), tol=1e-15)
    ta.propagate_until(span_s)
    return np.array(ta.state)


@pytest.mark.parametrize("a_km, span_s", [(6778.137, 86400.0), (8946.5, 864000.0)])
def test_the_force_model_matches_heyoka_within_a_metre(a_km, span_s):
    r = relay.run(FORCE_MODEL.format(a_km=a_km, wait_s=span_s))
    s = r.sample("S1", [0.0, span_s])
    # 2031-03-20T12:00:00 TT, 11401 days after J2000.
    truth = _heyoka_truth(s[0], span_s, 2451545.0 + 11401.0)
    miss_m = np.linalg.norm(s[1][:3] - truth[:3]) * 1e3
    print(f"relay vs heyoka: {miss_m:.4f} m after {span_s} s at {a_km} km")
    assert miss_m < 1.0, f"{miss_m} m after {span_s} s at {a_km} km"
