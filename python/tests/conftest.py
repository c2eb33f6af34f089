"""Shared fixtures: one short simulated VLP-16 sequence (3 s) reused by the tests."""
import numpy as np
import pytest

import form


@pytest.fixture(scope="session")
def sim():
    return form.Simulator(scene="urban", sensor="vlp16", motion="car", duration=3.0, seed=1)


@pytest.fixture(scope="session")
def sim_scans(sim):
    return [sim.scan(i) for i in range(sim.num_scans)]


@pytest.fixture
def one_thread():
    return form.Config(num_threads=1)


def organized_to_rings(points, times=None):
    """(rows, cols, 3) -> (N, 3) finite points with ring and column indices."""
    rows, cols, _ = points.shape
    flat = points.reshape(-1, 3)
    keep = np.isfinite(flat).all(axis=1) & (np.abs(flat).sum(axis=1) > 0)
    r, c = np.divmod(np.arange(rows * cols), cols)
    t = None if times is None else times.reshape(-1)[keep]
    return flat[keep], r[keep], c[keep], t
