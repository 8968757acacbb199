"""The spectral re-alignment: exact on the identity, and it undoes a drift of the whole layout."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from gmds_core import GeodesicOracle, evaluate_map
from gmds_core.geodesics.sampling import farthest_point_sampling
from gmds_core.shapes import humanoid
from gmds_core.spectral.alignment import spectral_realignment
from gmds_core.spectral.laplacian import commute_time_embedding
from gmds_core.surface_points import SurfacePoints

from ..conftest import needs_data, sumner_match


@pytest.fixture(scope="module")
def figure():
    source = humanoid(0.0, resolution=2)
    samples = farthest_point_sampling(GeodesicOracle(source, "fmm"), 80, rng=np.random.default_rng(0))
    return source, samples


def test_a_shape_against_itself_comes_back_to_the_identity(figure):
    source, samples = figure
    coordinates = commute_time_embedding(source, 30)
    # start from a map that sends every sample to a neighbouring vertex
    neighbour = source.faces[source.vertex_incident_face[0][samples]]
    start = SurfacePoints.from_vertices(source, np.where(neighbour[:, 0] != samples, neighbour[:, 0], neighbour[:, 1]))
    vertices = spectral_realignment(coordinates[samples], coordinates, source, start)
    assert np.mean(vertices == samples) > 0.9


@pytest.mark.parametrize("fraction", [0.02, 0.05])
def test_a_drift_of_the_whole_layout_is_undone(figure, fraction):
    source, samples = figure
    oracle = GeodesicOracle(source, "fmm")
    # every image slid the same way by a share of the figure's height (to the nearest vertex)
    shift = fraction * np.ptp(source.vertices[:, 1]) * np.array([0.0, 1.0, 0.0])
    _, drifted = cKDTree(source.vertices).query(source.vertices[samples] + shift)
    start = SurfacePoints.from_vertices(source, drifted)
    before = evaluate_map(oracle, start, samples).mean
    coordinates = commute_time_embedding(source, 30)
    vertices = spectral_realignment(coordinates[samples], coordinates, source, start)
    after = evaluate_map(oracle, SurfacePoints.from_vertices(source, vertices), samples).mean
    assert after < 0.2 * before


@needs_data
@pytest.mark.slow
def test_cat_layout_re_aligned():
    """cat-07: every region drifted by 0.01-0.02 at the fine levels before the re-alignment."""
    corr, oracle, messages = sumner_match("cat", 7)
    assert "spectral re-alignment kept: lower stress" in messages, messages
    assert evaluate_map(oracle, corr.target_points, corr.source_vertices).mean < 0.03
