import numpy as np
import pytest

import form


def test_simulator_is_deterministic_and_bounded(sim):
    assert len(sim) == sim.num_scans == 30
    assert (sim.rows, sim.cols) == (16, sim[0].scan.cols)
    a, b = sim[3], form.Simulator(scene="urban", sensor="vlp16", motion="car", duration=3.0, seed=1)[3]
    assert np.array_equal(a.points, b.points, equal_nan=True)
    assert a.stamp == pytest.approx(0.3)
    assert np.allclose(sim[-1].pose, sim.pose_at(sim[-1].stamp))
    assert np.allclose(sim.pose_at(0.0), np.eye(4))
    with pytest.raises(IndexError):
        sim[30]
    with pytest.raises(form.Error, match="scene"):
        form.Simulator(scene="moon")
    assert "urban" in form.scene_names() and "vlp16" in form.sensor_names()
    assert len(list(form.simulate(sensor="vlp16", duration=0.3))) == 3
    assert [s.stamp for s in form.Simulator(sensor="vlp16", duration=0.2)] == [0.0, 0.1]  # iterable
    # A clockwise head starting backwards: column 0 looks along -x, a quarter turn later along +y.
    cw = form.Simulator(sensor="vlp16", duration=0.1, clockwise=True, start_azimuth_deg=180.0, noise=False)[0]
    az = np.degrees(np.arctan2(cw.points[15, :, 1], cw.points[15, :, 0]))  # the lowest beam: ground
    cols = cw.points.shape[1]
    ok = np.isfinite(az)
    assert ok[0] and ok[cols // 4]
    assert abs(abs(az[0]) - 180.0) < 1.0 and abs(az[cols // 4] - 90.0) < 1.0


def test_trajectory_round_trip(tmp_path, sim):
    gt = sim.ground_truth()
    assert len(gt) == 30 and gt.poses.shape == (30, 4, 4)
    for fmt in ("tum", "kitti", "csv"):
        p = tmp_path / f"t.{fmt}"
        gt.save(p, fmt)
        back = form.read_trajectory(p)
        assert np.allclose(back.poses, gt.poses, atol=1e-9)
        if fmt != "kitti":
            assert np.array_equal(back.stamps, gt.stamps)
    form.write_trajectory(tmp_path / "pair.tum", (gt.stamps, gt.poses))
    assert np.array_equal(form.read_trajectory(tmp_path / "pair.tum").stamps, gt.stamps)
    with pytest.raises(ValueError, match="strictly increase"):
        form.Trajectory(np.zeros(30), gt.poses)
    with pytest.raises(ValueError, match="30 stamps but 2 poses"):
        form.Trajectory(gt.stamps, gt.poses[:2])
    with pytest.raises(form.Error, match="nope.tum"):
        form.read_trajectory(tmp_path / "nope.tum")


def test_metrics_on_hand_made_trajectories():
    # Straight line 0..40 m at 1 m per pose; the estimate is 1 % too long.
    n = 41
    stamps = np.arange(n) * 0.1
    gt = np.repeat(np.eye(4)[None], n, axis=0)
    gt[:, 0, 3] = np.arange(n)
    est = gt.copy()
    est[:, 0, 3] *= 1.01
    r = form.rte((stamps, gt), (stamps, est), window_m=10.0)
    assert r.num_windows == 31 and r.trans_rmse_m == pytest.approx(0.1) and r.rot_rmse_deg == pytest.approx(0.0)
    a = form.ate((stamps, gt), (stamps, est))
    assert a.trans_rmse_m == pytest.approx(np.sqrt(np.mean((0.01 * np.arange(n)) ** 2)))
    assert form.ate((stamps, gt), (stamps, gt), alignment="se3").trans_rmse_m == pytest.approx(0.0, abs=1e-12)
    rep = form.evaluate((stamps, gt), (stamps, est), windows_m=[10.0])
    assert rep.num_matched == n and rep.rte[0].trans_rmse_m == pytest.approx(0.1)
    assert "RTE" in rep.table() or "rte" in rep.table().lower()
    al = form.align((stamps, gt), (stamps, est))
    assert len(al) == n and al.gt.shape == (n, 4, 4)
    with pytest.raises(ValueError, match="alignment"):
        form.ate((stamps, gt), (stamps, est), alignment="best")
    with pytest.raises(form.Error):
        form.rte((stamps, gt), (stamps + 100.0, est))  # no overlap in time
    with pytest.raises(TypeError):
        form.rte(42, (stamps, est))


def test_reader_reads_a_written_folder(tmp_path):
    # A folder written by `form simulate` is read by form.read_scans (tested in test_cli_match.py);
    # here: the reader's errors.
    with pytest.raises(form.Error):
        form.read_scans(tmp_path / "does-not-exist")


def test_reader_on_shared_kitti_pcd():
    # Real data beside the checkout (../shared); skipped when absent.
    from pathlib import Path

    folder = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "kitti_raw_hdl64_154seq_first100" / "pcd"
    if not folder.is_dir():
        pytest.skip(f"{folder} not present")
    src = form.read_scans(folder)
    frames = [next(src), next(src)]
    est = form.Estimator(form.Config(num_threads=1))
    for f in frames:
        assert f.points.shape[0] == 64 and f.points.shape[2] == 3 and f.points.dtype == np.float32
        assert f.valid.sum() > 50000
        est.register_scan(f.scan, f.stamp)
    assert frames[1].stamp > frames[0].stamp and est.num_scans == 2
