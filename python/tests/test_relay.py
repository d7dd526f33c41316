"""The Python package against independent truth: circular orbits, Kepler periods, the
CLI's own JSON, and CCSDS OEM files read back by the independent `oem` parser."""

import json
import math
import os
import pathlib
import subprocess
import threading
import time
import warnings

import numpy as np
import pytest

import relay

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.relay"))
MU = 398600.4418

TWO = """
set mu 398600.4418 km^3/s^2
let r1 = 8000 km
let m = 10 kg
station S1 { a: r1, mass: 1000 kg }
station S2 { a: 9000 km, u: 90 deg, mass: 1000 kg }
payload A { mass: m, at: S1 }
eject A to S2 after 3600 s tof 5000 s
eject A to S1 after 2200.5 s tof 4000 s
simulate
report events, costs
"""

EPOCH = TWO.replace("let r1", "set epoch 2031-03-20T12:00:00 UTC\nlet r1")


def test_every_example_runs_and_returns_python_data():
    assert EXAMPLES, "examples/ is empty"
    for path in EXAMPLES:
        r = relay.run(path)
        assert r.events and isinstance(r.events[0], dict), path
        assert r.costs[0]["energy_km2_s2"] >= 0.0, path
        assert len(r.stations) >= 1, path
        assert len(r.payloads) >= 1, path


def test_a_tether_catches_and_tosses_and_the_payload_is_flown():
    r = relay.run(ROOT / "examples" / "tether_boost_facility.relay")
    catch, toss = r.events
    assert catch["tether"]["arm_minus_km"] * 1e3 == pytest.approx(81643.55, abs=0.01)
    assert toss["tether"]["phase_deg"] == pytest.approx(0.0, abs=1e-9)
    (p,) = r.payloads
    assert p["final_ra_km"] - 6378.137 == pytest.approx(35786, abs=2)
    # The payload sampled on its own orbit, just before the catch, and after the toss:
    # just before the catch it is at the tip.
    states = r.sample("P", [0.0, catch["time_s"] - 1e-6, toss["time_s"] + 100.0])
    assert len(states) == 3
    at_catch = states[1]
    tip = catch["tether"]["payload_r_km"]
    assert sum((a - b) ** 2 for a, b in zip(at_catch[:3], tip)) ** 0.5 < 1e-3


def test_run_matches_the_command_line_json():
    path = ROOT / "examples" / "base_case.relay"
    binary = ROOT / "target" / "release" / "relay"
    if not binary.exists():
        pytest.skip("the relay binary is not built")
    cli = json.loads(subprocess.run([str(binary), "run", str(path), "--json"],
                                    capture_output=True, text=True, check=True).stdout)
    r = relay.run(path)
    assert r.costs[0] == cli["costs"]
    assert [e["time_s"] for e in r.events] == [e["time_s"] for e in cli["events"]]


def test_a_station_on_a_circular_orbit_keeps_its_radius_and_speed_until_its_first_event():
    r = relay.run(TWO)
    first = r.events[0]["time_s"]
    ts = np.linspace(0.0, first, 51)[:-1]  # at the event itself, the state after it
    s = r.sample("S1", ts)
    assert s.shape == (50, 6)
    radius = np.linalg.norm(s[:, :3], axis=1)
    speed = np.linalg.norm(s[:, 3:], axis=1)
    assert np.max(np.abs(radius - 8000.0)) < 1e-6
    assert np.max(np.abs(speed - math.sqrt(MU / 8000.0))) < 1e-9


def test_sampling_a_whole_kepler_period_returns_to_the_start():
    text = TWO.replace("after 3600 s", "after 50000 s")
    r = relay.run(text)
    period = 2 * math.pi * math.sqrt(9000.0**3 / MU)
    s = r.sample("S2", [0.0, period])
    assert np.linalg.norm(s[0, :3] - s[1, :3]) < 1e-6
    assert np.linalg.norm(s[0, 3:] - s[1, 3:]) < 1e-9


def test_overrides_replace_let_constants_and_keep_their_units():
    light = relay.run(TWO, m="5 kg")
    heavy = relay.run(TWO, m="20 kg")
    assert heavy.costs[0]["energy_km2_s2"] > light.costs[0]["energy_km2_s2"]
    with pytest.raises(relay.RelayError) as e:
        relay.run(TWO, m="5 km")
    assert e.value.diagnostics[0].code == "relay::dimension"
    with pytest.raises(relay.RelayError) as e:
        relay.run(TWO, mass="5 kg")
    assert "no `let mass`" in str(e.value)
    assert "`m`" in e.value.diagnostics[0].help


def test_errors_are_exceptions_with_the_rendered_diagnostic_and_objects():
    bad = "station S1 { a: 8000 km, mass: 1 kg }\nstation S1 { a: 9000 km, mass: 1 kg }\neject X to S9 after 1 s tof 2 s\n"
    with pytest.raises(relay.RelayError) as e:
        relay.check(bad)
    d = e.value.diagnostics
    assert len(d) >= 2, "all problems in one run"
    assert all(x.severity == "error" and x.span and x.line for x in d)
    assert "help:" in str(e.value) and "×" in str(e.value)
    assert relay.check(TWO) == []
    with pytest.raises(OSError):
        relay.run(ROOT / "no" / "such.relay")


def test_sample_refuses_unknown_bodies_and_times_outside_the_mission():
    r = relay.run(TWO)
    with pytest.raises(ValueError, match="no station or payload"):
        r.sample("S7", [0.0])
    with pytest.raises(ValueError, match="outside"):
        r.sample("S1", [r.mission_time_s + 1e6])


def test_to_pandas_gives_every_table():
    pd = pytest.importorskip("pandas")
    frames = relay.run(TWO).to_pandas()
    assert set(frames) == {"events", "stations", "payloads", "costs", "convergence", "drift"}
    assert "final_ra_km" in frames["payloads"].columns
    assert isinstance(frames["events"], pd.DataFrame) and len(frames["events"]) == 4
    assert "initial_a_km" in frames["stations"].columns


def test_sweep_mirrors_the_command_line():
    rows = relay.sweep(TWO, op="A:1", vary="tof", start=0.9, stop=1.1, step=0.1)
    assert [round(r["value"], 6) for r in rows] == [0.9, 1.0, 1.1]
    assert rows[1]["tof_s"] == pytest.approx(5000.0)
    with pytest.raises(relay.RelayError, match="no payload"):
        relay.sweep(TWO, op="Z:1")


def test_optimize_is_seeded_and_lowers_the_cost():
    # The example's expectations are of its estimated plan, which the optimizer changes.
    text = "\n".join(line for line in (ROOT / "examples" / "base_case.relay").read_text().splitlines()
                     if not line.startswith("expect "))
    a = relay.optimize(text, "energy", method="de", seed=3, evaluations=400)
    b = relay.optimize(text, "energy", method="de", seed=3, evaluations=400)
    assert a.optimization["cost_after"] < a.optimization["cost_before"]
    assert a.optimization["cost_after"] == b.optimization["cost_after"]
    assert "eject" in a.script


def test_the_gil_is_released_during_solves():
    path = ROOT / "examples" / "optimize_base_case.relay"
    t0 = time.perf_counter()
    relay.run(path)
    one = time.perf_counter() - t0
    threads = [threading.Thread(target=relay.run, args=(path,)) for _ in range(2)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    two = time.perf_counter() - t0
    # Two solves on two threads; serialized by a held GIL they would take 2x. The bound
    # is loose: the optimizer itself uses both cores.
    assert two < 1.9 * one + 0.05, (one, two)


def _oem_states(path):
    from oem import OrbitEphemerisMessage

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # astropy on UTC years past its leap-second table
        msg = OrbitEphemerisMessage.open(str(path))
        segs = [(seg, list(seg.states)) for seg in msg.segments]
    return msg, segs


REQUIRED_HEADER = ["CCSDS_OEM_VERS", "CREATION_DATE", "ORIGINATOR"]
REQUIRED_META = ["OBJECT_NAME", "OBJECT_ID", "CENTER_NAME", "REF_FRAME", "TIME_SYSTEM",
                 "START_TIME", "STOP_TIME"]


@pytest.mark.parametrize("gravity", ["two_body", "j2"])
def test_oem_read_back_by_an_independent_parser_matches_relay_to_a_millimetre(tmp_path, gravity):
    pytest.importorskip("oem")
    from astropy.time import Time

    text = EPOCH.replace("simulate", f"set gravity {gravity}\nsimulate")
    r = relay.run(text)
    files = r.write_oem(tmp_path, step_s=300.0)
    assert sorted(os.path.basename(f) for f in files) == ["A.oem", "S1.oem", "S2.oem"]
    epoch0 = Time("2031-03-20T12:00:00", scale="utc")
    events = sorted({e["time_s"] for e in r.events})
    for f in files:
        raw = pathlib.Path(f).read_text()
        for k in REQUIRED_HEADER:
            assert f"\n{k} = " in "\n" + raw, (f, k)
        msg, segs = _oem_states(f)
        states = [(seg, st) for seg, sts in segs for st in sts]
        body = pathlib.Path(f).stem
        for seg in msg.segments:
            for k in REQUIRED_META:
                assert k in seg.metadata, (f, k)
            assert seg.metadata["CENTER_NAME"] == "EARTH"
            assert seg.metadata["REF_FRAME"] == "EME2000"
            assert seg.metadata["TIME_SYSTEM"] == "UTC"
        # One segment per arc: split at every event the body takes part in.
        assert len(msg.segments) >= 2, f
        times = np.array([(st.epoch - epoch0).sec for _, st in states])
        truth = r.sample(body, times)
        pos = np.array([st.position for _, st in states])
        vel = np.array([st.velocity for _, st in states])
        # A segment's last state is the one just before its event: relay's state a
        # microsecond earlier has the same velocity to 1e-8 km/s.
        ends = {(sts[-1].epoch - epoch0).sec for _, sts in segs[:-1]}
        starts = {(sts[0].epoch - epoch0).sec for _, sts in segs[1:]}
        # (The reader's times differ from the written ones by ~1e-12 s, so at an event
        # the side is given by the segment, not by the time.)
        before = r.sample(body, np.maximum(times - 1e-6, 0.0))
        after = r.sample(body, np.minimum(times + 1e-6, r.mission_time_s))
        near = lambda t, ts: any(abs(t - e) < 1e-7 for e in ts)
        pos_in_seg = [(k == 0, k == len(sts) - 1) for _, sts in segs for k in range(len(sts))]
        want_v = truth[:, 3:].copy()
        for i, (first, last) in enumerate(pos_in_seg):
            if last and near(times[i], ends):
                want_v[i] = before[i, 3:]
            elif first and near(times[i], starts):
                want_v[i] = after[i, 3:]
        assert np.max(np.linalg.norm(pos - truth[:, :3], axis=1)) < 1e-6, f  # 1 mm
        assert np.max(np.linalg.norm(vel - want_v, axis=1)) < 1e-6, f  # 1 mm/s
        # Segment boundaries fall on events.
        for seg in msg.segments[1:]:
            t = (seg.useable_start_time - epoch0).sec
            assert min(abs(t - e) for e in events) < 1e-5, (f, t)


def test_czml_has_the_packets_cesium_needs(tmp_path):
    r = relay.run(EPOCH)
    out = tmp_path / "m.czml"
    r.write_czml(out, step_s=120.0)
    doc = json.loads(out.read_text())
    assert doc[0]["id"] == "document" and doc[0]["version"] == "1.0"
    assert doc[0]["clock"]["interval"].startswith("2031-03-20T12:00:00")
    ids = {p["id"] for p in doc}
    assert {"S1", "S2", "A"} <= ids
    assert sum(1 for p in doc if p["id"].startswith("event/")) == len(r.events)


def test_the_dask_example_runs_on_a_local_cluster(tmp_path):
    pytest.importorskip("dask.distributed")
    pytest.importorskip("matplotlib")
    import csv
    import sys

    script = ROOT / "examples" / "python" / "sweep_dask.py"
    done = subprocess.run(
        [sys.executable, str(script), "--spacings", "3", "--masses", "2", "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stderr
    rows = list(csv.DictReader(open(tmp_path / "costs.csv")))
    assert len(rows) == 6 and all(r["status"] == "ok" for r in rows)
    # Against a direct run of the same design.
    direct = relay.run(ROOT / "examples" / "spacing_grid.relay", spacing_dv="0.5 km/s",
                       payload_mass="5.0 kg")
    mid = [r for r in rows if float(r["spacing_km_s"]) == 0.5 and float(r["payload_mass_kg"]) == 5.0]
    assert float(mid[0]["energy_km2_s2"]) == direct.costs[0]["energy_km2_s2"]
    assert (tmp_path / "energy_cost.png").stat().st_size > 1000


CESIUM = ROOT / "python" / "tests" / "cesium"


def test_cesiumjs_loads_the_czml_and_plays_relay_positions(tmp_path):
    """CesiumJS's own CZML loader (@cesium/engine, under Node) reads the document, keeps
    its clock and entities, and its interpolated positions are relay's."""
    import shutil

    if not (CESIUM / "node_modules").exists() or shutil.which("node") is None:
        if os.environ.get("RELAY_REQUIRE_CESIUM"):
            pytest.fail("CesiumJS is not installed: npm ci --prefix python/tests/cesium")
        pytest.skip("CesiumJS is not installed (npm ci --prefix python/tests/cesium)")
    r = relay.run(EPOCH)
    path = tmp_path / "m.czml"
    r.write_czml(path, step_s=60.0)
    # On samples and between them (Cesium's Hermite interpolation): within 1 cm.
    offsets = [0.0, 600.0, 1234.5, 3599.0, 5000.0, 9000.0, 12000.25]
    ran = subprocess.run(
        ["node", str(CESIUM / "check.mjs"), str(path), json.dumps({"S1": offsets, "A": offsets})],
        capture_output=True, text=True, timeout=120, cwd=CESIUM,
    )
    assert ran.returncode == 0, ran.stderr
    got = json.loads(ran.stdout)
    assert got["entities"][:3] == ["S1", "S2", "A"]
    assert sum(1 for e in got["entities"] if e.startswith("event/")) == len(r.events)
    assert got["start"] == "2031-03-20T12:00:00.000000Z"
    assert got["stop"] == "2031-03-20T16:06:40.500000Z"
    for body in ("S1", "A"):
        want = r.sample(body, offsets)[:, :3] * 1e3
        for t, g, w in zip(offsets, got["positions"][body], want):
            assert np.linalg.norm(np.array(g) - w) < 1e-2, (body, t, g, w)


def test_cesium_interpolates_a_year_long_campaign_within_a_kilometre(tmp_path):
    """Between samples, as CesiumJS interpolates them (its own loader, Hermite through the
    samples' velocities), every body of the year-long campaign is within a kilometre of
    relay's trajectory, at the default sampling and its size budget."""
    import shutil

    if not (CESIUM / "node_modules").exists() or shutil.which("node") is None:
        if os.environ.get("RELAY_REQUIRE_CESIUM"):
            pytest.fail("CesiumJS is not installed: npm ci --prefix python/tests/cesium")
        pytest.skip("CesiumJS is not installed (npm ci --prefix python/tests/cesium)")
    r = relay.run(ROOT / "examples" / "campaign.relay")
    path = tmp_path / "campaign.czml"
    r.write_czml(path)
    assert path.stat().st_size < 16_000_000
    end = r.mission_time_s
    rng = np.random.default_rng(7)
    # Every station over the year, and a few payloads over their own days.
    asked = {s: sorted(rng.uniform(0.0, end, 2000).tolist()) for s in ("S1", "S2", "S3", "S4", "S5")}
    for name in ("U1_c1", "D1_c45", "U1_c91"):
        times = [e["time_s"] for e in r.events if e.get("payload") == name]
        t0, t1 = min(times), max(times)
        asked[name] = sorted(rng.uniform(t0, t1, 300).tolist())
    offsets = tmp_path / "offsets.json"
    offsets.write_text(json.dumps(asked))
    ran = subprocess.run(
        ["node", str(CESIUM / "check.mjs"), str(path), "@" + str(offsets)],
        capture_output=True, text=True, timeout=300, cwd=CESIUM,
    )
    assert ran.returncode == 0, ran.stderr
    got = json.loads(ran.stdout)["positions"]
    for body, times in asked.items():
        want = r.sample(body, times)[:, :3] * 1e3
        miss = np.linalg.norm(np.array(got[body], dtype=float) - want, axis=1)
        assert miss.max() < 1000.0, (body, times[int(miss.argmax())], miss.max())


def test_mission_tests_as_data_and_junit_read_by_an_xml_parser(tmp_path):
    import xml.etree.ElementTree as ET

    (tmp_path / "pass.relay").write_text(TWO + "expect vrel < 1 km/s\n")
    (tmp_path / "fail.relay").write_text(TWO + "expect cost energy < 1e-9 km^2/s^2\n")
    results = relay.test(tmp_path)
    by_name = {pathlib.Path(r["path"]).name: r for r in results}
    assert by_name["pass.relay"]["verdict"] == "passed"
    failed = by_name["fail.relay"]
    assert failed["verdict"] == "failed"
    [e] = failed["expectations"]
    assert e["quantity"] == "cost energy" and e["passed"] is False
    assert e["got"] == pytest.approx(relay.run(TWO).costs[0]["energy_km2_s2"], rel=1e-12)
    assert "line 12" in failed["reasons"][0]
    # Blessing writes a snapshot, which then holds.
    [blessed] = relay.test(tmp_path / "pass.relay", bless=True)
    assert blessed["blessed"] == "new" and (tmp_path / "pass.snapshot.json").exists()
    assert relay.test(tmp_path / "pass.relay")[0]["verdict"] == "passed"
    with pytest.raises(ValueError):
        relay.test(tmp_path, rtol=-1.0)
    # The command line's JUnit XML, read by the standard library's parser.
    binary = ROOT / "target" / "release" / "relay"
    if not binary.exists():
        pytest.skip("the relay binary is not built")
    junit = tmp_path / "out" / "junit.xml"
    junit.parent.mkdir()
    done = subprocess.run([str(binary), "test", str(tmp_path), "--junit", str(junit)],
                          capture_output=True, text=True)
    assert done.returncode == 1, done.stdout + done.stderr
    suite = ET.parse(junit).getroot().find("testsuite")
    assert suite.get("tests") == "2" and suite.get("failures") == "1"
    cases = {pathlib.Path(c.get("name")).name: c for c in suite.findall("testcase")}
    assert cases["pass.relay"].find("failure") is None
    failure = cases["fail.relay"].find("failure")
    assert "expect cost energy < 1e-9 km^2/s^2" in failure.get("message")


DISPERSION = ROOT / "examples" / "base_case_dispersion.relay"


def test_monte_carlo_from_python_is_the_cli_s_and_agrees_with_the_linear_analysis():
    r = relay.run(DISPERSION, samples=4000, seed=3)
    mc = r.dispersion["monte_carlo"]
    assert mc["samples"] == 4000 and mc["seed"] == 3
    cli = json.loads(subprocess.run(
        [str(ROOT / "target" / "release" / "relay"), "run", str(DISPERSION), "--json",
         "--samples", "4000", "--seed", "3"],
        capture_output=True, text=True, check=True).stdout)
    assert cli["dispersion"]["monte_carlo"] == mc
    # Every catch within the binomial noise of the linear (corrected) probability.
    for lin, s in zip(r.dispersion["throws"], mc["throws"]):
        p = lin["correction"]["pickup"]
        noise = math.sqrt(p * (1 - p) / mc["samples"])
        assert abs(s["pickup"] - p) <= 4.5 * noise + 3e-3, (lin, s)
    with pytest.raises(relay.RelayError):
        relay.run(DISPERSION, samples=0)
    with pytest.raises(relay.RelayError):
        relay.run(ROOT / "examples" / "base_case.relay", samples=10)


def test_monte_carlo_shards_merge_into_the_whole_run():
    whole = relay.run(DISPERSION, samples=900, seed=5).dispersion["monte_carlo"]
    parts = [relay.run(DISPERSION, samples=900, seed=5, shard=(k, 3)) for k in (1, 2, 3)]
    merged = relay.merge_monte_carlo(parts)
    assert merged["samples"] == 900 and merged["pickup"] == whole["pickup"]
    for m, w in zip(merged["throws"], whole["throws"]):
        assert m["pickup"] == w["pickup"]
        assert np.allclose(m["miss_sigma_m"], w["miss_sigma_m"], rtol=1e-9)
    with pytest.raises(relay.RelayError):
        relay.merge_monte_carlo(parts[:2])


def test_the_monte_carlo_dask_example_runs_on_a_local_cluster(tmp_path):
    pytest.importorskip("dask.distributed")
    import sys

    script = ROOT / "examples" / "python" / "monte_carlo_dask.py"
    out = tmp_path / "mc.json"
    done = subprocess.run(
        [sys.executable, str(script), "--samples", "1200", "--shards", "3", "--out", str(out)],
        capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stderr
    merged = json.loads(out.read_text())
    whole = relay.run(DISPERSION, samples=1200, seed=1).dispersion["monte_carlo"]
    assert merged["samples"] == 1200 and merged["pickup"] == whole["pickup"]


def test_oem_covariance_blocks_read_back_by_an_independent_parser(tmp_path):
    pytest.importorskip("oem")
    from oem import OrbitEphemerisMessage

    subprocess.run([str(ROOT / "target" / "release" / "relay"), "run", str(DISPERSION),
                    "--oem", str(tmp_path)], capture_output=True, check=True)
    segs = list(OrbitEphemerisMessage.open(str(tmp_path / "U1.oem")))
    covs = [list(s.covariances) for s in segs]
    # A throw and a catch for each of U1's four flights; none while it rides a station.
    assert [len(c) for c in covs if c] == [2, 2, 2, 2]
    first = [c for c in covs if c][0][0]
    assert first.frame == "EME2000"
    # 1 mm/s on each axis of the thrower's frame: 1e-12 km^2/s^2 on each inertial axis.
    assert np.allclose(np.diag(first.matrix)[3:], 1e-12, rtol=1e-7)
    assert np.allclose(first.matrix, first.matrix.T)


@pytest.mark.parametrize("suffix", [".parquet", ".csv"])
def test_the_samples_table_is_read_by_pandas_and_polars_and_its_shards_concatenate(tmp_path, suffix):
    pd = pytest.importorskip("pandas")
    pl = pytest.importorskip("polars")
    exe = str(ROOT / "target" / "release" / "relay")

    def run(out, *extra):
        done = subprocess.run(
            [exe, "run", str(DISPERSION), "--json", "--samples", "600", "--seed", "7",
             "--samples-out", str(out), *extra],
            capture_output=True, text=True, check=True)
        return json.loads(done.stdout)["dispersion"]["monte_carlo"]

    whole = tmp_path / f"whole{suffix}"
    mc = run(whole)
    read_pd = pd.read_parquet if suffix == ".parquet" else pd.read_csv
    read_pl = pl.read_parquet if suffix == ".parquet" else pl.read_csv
    table, other = read_pd(whole), read_pl(whole)
    columns = ["sample", "seed", "payload", "op", "station", "miss_r_m", "miss_s_m",
               "miss_w_m", "speed_m_s", "caught", "correction_dv_m_s", "status"]
    assert list(table.columns) == columns and other.columns == columns
    assert len(table) == 600 * len(mc["throws"]) == other.height
    assert (table["seed"] == 7).all() and (table["status"] == "flown").all()
    # The caught fraction of every catch is the JSON's pickup; its misses' spread the
    # JSON's sigma.
    for t in mc["throws"]:
        rows = table[(table["payload"] == t["payload"]) & (table["op"] == t["op"])]
        assert len(rows) == 600
        assert rows["caught"].mean() == pytest.approx(t["pickup"], abs=1e-12)
        for k, axis in enumerate(["miss_r_m", "miss_s_m", "miss_w_m"]):
            assert rows[axis].std() == pytest.approx(t["miss_sigma_m"][k], rel=1e-9)
    assert other.filter(pl.col("caught")).height == int(table["caught"].sum())
    # Three shards' tables together are the whole run's rows.
    parts = []
    for k in (1, 2, 3):
        out = tmp_path / f"part{k}{suffix}"
        run(out, "--shard", f"{k}/3")
        parts.append(read_pd(out))
    joined = pd.concat(parts).sort_values(["sample", "payload", "op"]).reset_index(drop=True)
    ordered = table.sort_values(["sample", "payload", "op"]).reset_index(drop=True)
    pd.testing.assert_frame_equal(joined, ordered)


def _book_python_blocks():
    """Every ```python block of the user's book, with the page and line it starts on."""
    out = []
    for page in sorted((ROOT / "docs" / "src").rglob("*.md")):
        lines = page.read_text().splitlines()
        k = 0
        while k < len(lines):
            if lines[k].strip() == "```python":
                start = k + 1
                k += 1
                while not lines[k].startswith("```"):
                    k += 1
                out.append((f"{page.relative_to(ROOT)}:{start}", "\n".join(lines[start:k])))
            k += 1
    return out


@pytest.mark.parametrize("where,code", _book_python_blocks(), ids=lambda v: str(v).split("\n")[0])
def test_every_python_block_of_the_book_runs(where, code, tmp_path, monkeypatch):
    """The book's Python runs as written, in a folder with the examples (as from the
    repository's root)."""
    import shutil

    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    exec(compile(code, where, "exec"), {"__name__": "__book__"})


def test_the_book_has_python_blocks():
    assert len(_book_python_blocks()) >= 1
