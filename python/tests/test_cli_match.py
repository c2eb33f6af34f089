"""The Python bindings against the C++ command on the same data: `form simulate` writes a
folder, `form run -j 1` estimates it, and the Python Estimator (num_threads=1) on the scans
read back through form.read_scans must give the same trajectories."""
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import form


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    exe = os.environ.get("FORM_BIN", "")
    if not exe or not Path(exe).is_file():
        pytest.skip("FORM_BIN (the built `form` command) not set; run through ctest")
    root = tmp_path_factory.mktemp("cli")
    data, out = root / "sim", root / "out"
    subprocess.run([exe, "simulate", "--scene", "urban", "--sensor", "vlp16", "--motion", "car", "--duration", "3",
                    "--seed", "1", "--progress", "0", "--out", str(data)], check=True, capture_output=True)
    subprocess.run([exe, "run", str(data), "-j", "1", "-q", "-o", str(out)], check=True, capture_output=True)
    return data, out


def test_same_trajectory_as_form_run(cli_run):
    data, out = cli_run
    cpp_causal = form.read_trajectory(out / "poses_causal.tum")
    cpp_smoothed = form.read_trajectory(out / "poses_smoothed.tum")
    frames = list(form.read_scans(data))
    assert len(frames) == 30 == len(cpp_causal)
    causal, smoothed = form.run(frames, form.Config(num_threads=1))
    for py, cpp in ((causal, cpp_causal), (smoothed, cpp_smoothed)):
        assert np.max(np.abs(py.stamps - cpp.stamps)) < 1e-9  # TUM stamps are written to the nanosecond
        assert np.max(np.abs(py.poses - cpp.poses)) < 1e-9


def test_reader_frames_and_ground_truth(cli_run, sim):
    data, _ = cli_run
    src = form.open_source(data)
    assert "KITTI" in src.description or "kitti" in src.description.lower()
    assert src.size_hint == 30
    gt = src.ground_truth()
    assert gt is not None and np.allclose(gt.poses, sim.ground_truth().poses, atol=1e-6)
    f = next(iter(src))
    assert f.index == 0 and f.stamp == 0.0 and f.points.shape[0] == 16 and f.points.shape[2] == 3
    assert f.valid.sum() > 0.5 * f.valid.size
    assert form.detect_format(data) == "kitti"
    rest = list(src)
    assert len(rest) == 29 and rest[-1].index == 29


def test_empty_scan_file_is_skipped_with_a_warning(cli_run, tmp_path):
    data, _ = cli_run
    copy = tmp_path / "seq"
    shutil.copytree(data, copy)
    empty = sorted((copy / "velodyne").glob("*.bin"))[5]
    empty.write_bytes(b"")
    with pytest.warns(UserWarning, match=empty.name):
        frames = list(form.open_source(copy))
    assert len(frames) == 29 and 5 not in [f.index for f in frames]
