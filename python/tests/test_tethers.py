"""Throws aimed tip to tip under J2 against heyoka: the payload released at one tether's
tip, flown by heyoka's Taylor method (tol 1e-15) on the J2 field written here, meets the
next tether's tip, computed here from that station's centre of mass, phase, arm and tip
speed."""

import numpy as np
import pytest

import relay

HOPS = """
set mu 398600.4418 km^3/s^2
set gravity j2
station T1 { a: 8946.5 km, u: 45 deg, mass: 990 kg,
             tether: { length: 10 km, mass: 100 kg, centroid: 5 km, grapple: 10 kg, spin: auto } }
station T2 { a: 12239 km, u: 45 deg, mass: 990 kg,
             tether: { length: 10 km, mass: 100 kg, centroid: 5 km, grapple: 10 kg, spin: auto } }
station T3 { a: 17719 km, u: 45 deg, mass: 990 kg,
             tether: { length: 10 km, mass: 100 kg, centroid: 5 km, grapple: 10 kg, spin: auto } }
payload P { mass: 10 kg, at: T1 }
eject P to T2
eject P to T3
simulate
"""

MU, J2, R = 398600.4418, 1.08262668e-3, 6378.137


def _heyoka_j2(state0, span_s):
    hy = pytest.importorskip("heyoka")
    x, y, z, vx, vy, vz = hy.make_vars("x", "y", "z", "vx", "vy", "vz")
    r = hy.sqrt(x**2 + y**2 + z**2)
    # The potential of a point mass and J2, its gradient by heyoka's own differentiation.
    U = MU / r * (1.0 - J2 * (R / r) ** 2 * (1.5 * (z / r) ** 2 - 0.5))
    acc = [hy.diff(U, c) for c in (x, y, z)]
    sys = [(x, vx), (y, vy), (z, vz), (vx, acc[0]), (vy, acc[1]), (vz, acc[2])]
    ta = hy.taylor_adaptive(sys, list(state0), tol=1e-15)
    ta.propagate_until(span_s)
    return np.array(ta.state)


def _tip(ev):
    """The tip's state from the event's centre of mass, the arm's phase from the local
    vertical (turned with the orbit), the arm and the tip's speed about the centre."""
    r, v = np.array(ev["r_km"]), np.array(ev["v_minus_km_s"])
    t = ev["tether"]
    up = r / np.linalg.norm(r)
    axis = np.cross(r, v)
    axis /= np.linalg.norm(axis)
    ahead = np.cross(axis, up)
    ph = np.radians(t["phase_deg"])
    arm = up * np.cos(ph) + ahead * np.sin(ph)
    return r + arm * t["arm_minus_km"], v + np.cross(axis, arm) * t["tip_speed_minus_km_s"]


def test_every_hop_meets_the_next_tip_under_j2_by_heyoka():
    res = relay.run(HOPS)
    events = res.events
    assert [e["kind"] for e in events] == ["ejection", "attachment"] * 2
    for toss, catch in [(events[0], events[1]), (events[2], events[3])]:
        pr, pv = _tip(toss)
        # The toss leaves at the tip's state.
        assert np.linalg.norm(pr - np.array(toss["tether"]["payload_r_km"])) < 1e-9
        assert np.linalg.norm(pv - np.array(toss["tether"]["payload_v_km_s"])) < 1e-12
        flown = _heyoka_j2(np.concatenate([pr, pv]), catch["time_s"] - toss["time_s"])
        cr, cv = _tip(catch)
        miss_m = np.linalg.norm(flown[:3] - cr) * 1e3
        closing_m_s = np.linalg.norm(flown[3:] - cv) * 1e3
        print(f"hop to {catch['station']}: miss {miss_m:.2e} m, closing {closing_m_s:.2e} m/s")
        assert miss_m < 1e-3 and closing_m_s < 1e-3
