"""Tests of dampviz.study: batch studies serially, on a local pool, on a Dask cluster, and the CLI."""

import importlib
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import dampviz as dv

ROOT = Path(__file__).resolve().parent.parent
ROADS = [dv.StudyRoad(), dv.StudyRoad("seed 1 rough", seed=1, road_scale=1.5)]


@pytest.fixture(scope="module")
def setups():
    car = dv.Vehicle.v8_supercar()
    front = dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_front.csv")
    rear = dv.DamperModel.from_csv(ROOT / "data" / "dampers" / "example_rear.csv")
    base = dv.Setup.from_clicks(car, front, rear)
    return {"default": base, "soft front LS bump": base.with_clicks("front", "ls_bump", 7)}


@pytest.fixture(scope="module")
def serial(setups):
    return dv.study(setups, roads=ROADS, client="serial")


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as c:
        yield c


def test_rows_in_input_order_with_clicks_and_metrics(serial, setups):
    assert len(serial) == 2 * 1 * 2
    assert list(serial["setup"]) == ["default", "default", "soft front LS bump",
                                     "soft front LS bump"]
    assert list(serial["road"]) == ["track road", "seed 1 rough"] * 2
    assert list(serial.columns[:3]) == ["setup", "track", "road"]
    assert serial["FL_ls_bump"].tolist() == [4, 4, 7, 7] and serial["RR_ls_bump"].tolist() == [2] * 4
    assert not any("time" in c and c != "lap_time_s" for c in serial.columns)
    assert not any("host" in c or "worker" in c for c in serial.columns)
    # each row is exactly the lap of its combination, by an independent path
    log = dv.simulate_lap(setups["soft front LS bump"], seed=1, road_scale=1.5)
    h = dv.damper_histogram(log)
    row = serial.iloc[3]
    assert row["FL_ls_bump_pct"] == h["FL"].ls_bump_pct
    assert row["RR_skewness"] == h["RR"].skewness
    assert row["lap_time_s"] == log.meta["grip_lap_time_s"]
    v = log.channel("vel_FR_m_s")
    assert row["FR_v_rms_damper_m_s"] == pytest.approx(np.sqrt(np.mean(v ** 2)), rel=1e-12)
    # tyre-load fluctuation about the quasi-static load of the same accelerations
    fluct = log.channel("tyre_load_RL_n") - log.channel("tyre_load_qs_RL_n")
    static = setups["default"].vehicle.static_corner_load_n("rear")
    assert row["RL_tyre_load_rms_pct"] == pytest.approx(
        100 * np.sqrt(np.mean(fluct ** 2)) / static, rel=1e-12)
    assert row["RL_tyre_load_rms_pct"] < 40.0        # not the steady load transfer (42-48 %)
    assert bool(row["front_rule_pass"]) == all(
        dv.histogram_verdict(h[c], dv.HistogramTargets()).status == "pass" for c in ("FL", "FR"))
    # the rougher road moves the dampers faster
    assert serial.iloc[1]["FL_v_rms_damper_m_s"] > serial.iloc[0]["FL_v_rms_damper_m_s"]


def test_study_lap_time_is_the_grip_lap(serial, setups):
    # one lap, one truth: the study's lap time is dv.grip_lap's for the same setup, track and
    # road (the memoised run: equal, not just within the 1 ms the lap is good to)
    for i, name in enumerate(["default", "default", "soft front LS bump", "soft front LS bump"]):
        road = ROADS[i % 2]
        lap = dv.grip_lap(setups[name], seed=road.seed, road_scale=road.road_scale)
        assert serial["lap_time_s"].iloc[i] == lap.lap_time_s
    only = dv.study(setups["default"], metrics=["lap_time"], client="serial")
    assert only["lap_time_s"].iloc[0] == dv.grip_lap(setups["default"]).lap_time_s
    # the front LS change moves the fluctuation by more than its share of the steady transfer
    assert serial["FL_tyre_load_rms_pct"].iloc[0] != serial["FL_tyre_load_rms_pct"].iloc[2]


def test_study_over_seeds_gives_means_and_bands(setups):
    df = dv.study(setups["default"], metrics=["lap_time", "front_rule", "histogram"],
                  client="serial", seeds=(0, 1, 2))
    laps = [dv.grip_lap(setups["default"], seed=k).lap_time_s for k in (0, 1, 2)]
    band = dv.band_of(laps)
    assert df["lap_time_s"].iloc[0] == pytest.approx(band.mean, rel=1e-12)
    assert df["lap_time_s_pm"].iloc[0] == pytest.approx(band.half_width, rel=1e-12)
    assert df["front_rule_verdict"].iloc[0] in ("pass", "marginal", "fail")
    assert bool(df["front_rule_pass"].iloc[0]) == (df["front_rule_verdict"].iloc[0] == "pass")
    cols = list(df.columns)
    assert cols[cols.index("FL_ls_bump_pct") + 1] == "FL_ls_bump_pct_pm"
    with pytest.raises(ValueError, match="distinct"):
        dv.study(setups["default"], client="serial", seeds=[1, 1])


def test_local_pool_equals_serial_exactly(serial, setups):
    pooled = dv.study(setups, roads=ROADS, n_workers=2, chunk_size=1)
    assert pooled.equals(serial)


def test_dask_cluster_equals_serial_exactly(serial, setups, cluster):
    from dask.distributed import Client
    with Client(cluster) as client:
        seen = []
        on_cluster = dv.study(setups, roads=ROADS, client=client, chunk_size=1,
                              progress=lambda done, total: seen.append((done, total)))
    assert on_cluster.equals(serial)
    assert seen[-1] == (4, 4) and [d for d, _ in seen] == sorted(d for d, _ in seen)


def test_cli_runs_a_study_file_on_a_scheduler_address(tmp_path, cluster):
    study_file = tmp_path / "study.json"
    study_file.write_text(json.dumps({
        "dampviz_study": 1, "front_model": "example_front.csv", "rear_model": "example_rear.csv",
        "setups": [{"name": "default"}],
        "grid": {"front.hs_rebound": [10, 12]},
        "roads": [{"name": "seed 0"}], "metrics": ["histogram", "front_rule"]}))
    out = tmp_path / "results.csv"
    proc = subprocess.run([sys.executable, "-m", "dampviz.study", str(study_file), "--scheduler",
                           cluster.scheduler_address, "--out", str(out)], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "3/3 laps" in proc.stderr and "3 rows" in proc.stderr
    got = pd.read_csv(out)
    expect = dv.study_from_file(study_file, client="serial")
    assert list(got["setup"]) == ["default", "grid 1", "grid 2"]
    assert got["FL_hs_rebound"].tolist() == [11, 10, 12]
    pd.testing.assert_frame_equal(got, expect, check_exact=True)


def test_cli_reports_a_bad_study_file(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"dampviz_study": 1, "setups": [{"name": "x",
                                                                "front": {"ls_bump": 99}}]}))
    mod = importlib.import_module("dampviz.study")        # dv.study is the function
    assert callable(mod)                                  # and the module calls it too
    cli = importlib.import_module("dampviz.study_cli")    # python -m dampviz.study runs this
    assert cli.main([str(bad), "--serial", "--out", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "setups[0]" in err and "ls_bump" in err and "99" in err
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize("data, pattern", [
    ({"dampviz_study": 2}, r"field 'dampviz_study' must be 1, got 2"),
    ({"dampviz_study": 1, "setup": []}, r"unknown field\(s\) \['setup'\]"),
    ({"dampviz_study": 1, "grid": {"front.lsbump": [1]}}, r"grid key 'front.lsbump' must be"),
    ({"dampviz_study": 1, "grid": {"rear.ls_bump": []}}, r"grid\['rear.ls_bump'\] must be a"),
    ({"dampviz_study": 1, "tracks": ["nowhere.json"]}, r"tracks\[0\]: file 'nowhere.json' not"),
    ({"dampviz_study": 1, "roads": [{"name": "r", "seed": -1}]},
     r"roads\[0\].*seed must be an integer >= 0, got -1"),
    ({"dampviz_study": 1, "roads": [{"name": "r", "grip": 1}]},
     r"roads\[0\] has unknown field\(s\) \['grip'\]"),
    ({"dampviz_study": 1, "metrics": ["cpl"]}, r"field 'metrics' must be a non-empty list"),
    ({"dampviz_study": 1, "setups": [{"name": "a"}, {"name": "a"}]}, r"'a' appears twice"),
])
def test_bad_study_files(tmp_path, data, pattern):
    p = tmp_path / "s.json"
    p.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=pattern):
        dv.read_study_file(p)


def test_bad_arguments(setups):
    with pytest.raises(ValueError, match=r"setups is empty"):
        dv.study([])
    with pytest.raises(ValueError, match=r"unknown metric\(s\) \['speed'\]"):
        dv.study(setups, metrics=["speed"])
    with pytest.raises(ValueError, match=r"tracks must hold dampviz Tracks, got str"):
        dv.study(setups, tracks=["synthetic"])
    with pytest.raises(ValueError, match=r"road_scale must be in \[0, 100\]"):
        dv.study(setups, roads=[{"name": "x", "road_scale": -1.0}])
    with pytest.raises(ValueError, match=r"client must be None .* got int"):
        dv.study(setups, client=3)
    with pytest.raises(ValueError, match=r"n_workers must be an integer >= 1"):
        dv.study(setups, n_workers=0)


@pytest.mark.parametrize("total, workers", [(1, 1), (1, 2), (4, 2), (7, 1), (200, 2), (37, 3),
                                            (10_000, 80)])
def test_default_chunks_cover_every_combination_in_order(total, workers):
    from dampviz.study import _chunk_sizes
    sizes = _chunk_sizes(total, workers)
    assert sum(sizes) == total and min(sizes) >= 1 and max(sizes) <= 16
    assert sizes == sorted(sizes, reverse=True)               # large first, small at the end
    assert sizes[-1] == 1                                     # the last task is a single lap
    # at the end, at most one lap more than an even share of what is left per worker
    for k, n in enumerate(sizes):
        assert n <= max(1, sum(sizes[k:]) // (2 * workers))


def test_local_cluster_default_chunks_equal_serial_exactly(serial, setups):
    distributed = pytest.importorskip("dask.distributed")
    from dampviz.study import LOCAL_CLUSTER_CONFIG, local_cluster

    def worker_state():
        import os
        import dask
        from dampviz import study as st
        return ({k: dask.config.get(k) for k in LOCAL_CLUSTER_CONFIG}, st._tuned_pid == os.getpid())

    with local_cluster(2) as c, distributed.Client(c) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        got = dv.study(setups, roads=ROADS, client=client)               # default chunks
        uneven = dv.study(setups, roads=ROADS[:1] * 3, client=client, chunk_size=4)
        states = list(client.run(worker_state).values())
    assert got.equals(serial)
    assert uneven.equals(dv.study(setups, roads=ROADS[:1] * 3, client="serial"))
    assert all(cfg == LOCAL_CLUSTER_CONFIG for cfg, _ in states)
    assert any(tuned for _, tuned in states)            # a worker that ran a task is tuned
    with pytest.raises(ValueError, match=r"n_workers must be an integer >= 1"):
        local_cluster(0)


def test_bad_chunk_size(setups):
    with pytest.raises(ValueError, match=r"chunk_size must be an integer >= 1, got 0"):
        dv.study(setups, roads=ROADS, n_workers=1, chunk_size=0)
