"""Virtual makeup (Section 6.2) on the real faces: the lip mask and a UV check against the truth."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from gmds_core import GMDSOptions, propagate_texture, read_mesh
from gmds_core.calculus.texture_transfer import carry_uv
from gmds_core.errors import GMDSError
from gmds_core.solver.partial import rim_band

from ..conftest import DATA, needs_data


def test_rim_band_masks_the_nearest_boundary_loop_only(cylinder):
    z = cylinder.vertices[:, 2]
    top, bottom = z.max(), z.min()
    band = rim_band(cylinder, np.array([0.0, 0.0, top + 1.0]), 0.3)
    assert band[np.isclose(z, top)].all()
    assert not band[np.isclose(z, bottom)].any()
    assert not band[z < top - 0.3 - 1e-9].any()
    assert band[z > top - 0.2].all()


def test_rim_band_refuses_a_closed_surface(sphere):
    with pytest.raises(GMDSError, match="no boundary loop"):
        rim_band(sphere, np.zeros(3), 0.1)


def _face(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_mesh(DATA / "faces" / f"{name}.obj")


def _vertex_uv(mesh):
    uv = np.full((mesh.n_vertices, 2), np.nan)
    uv[mesh.faces.ravel()] = mesh.uv[mesh.face_uv.ravel()]
    return uv


@needs_data
def test_makeup_with_the_lip_mask_carries_the_neutral_uvs_onto_the_open_mouth():
    """The faces share one UV layout and vertex order, so the carried UVs have a known truth.

    jawOpen matched directly into the neutral face comes out mirrored (docs/calculus.md);
    with the neutral face's lips masked and the map inverted it is exact at the median.
    """
    neutral, jaw = _face("generic_neutral_mesh"), _face("jawOpen")
    landmarks = np.loadtxt(DATA / "faces" / "landmarks.txt", dtype=np.int64)
    lips = rim_band(neutral, neutral.vertices[landmarks[60:68]].mean(axis=0), 0.8)
    assert 500 < lips.sum() < 2000  # the lips, not the face
    options = GMDSOptions(n_samples=100, levels=6, dense=True)
    (painted,) = propagate_texture(neutral, [jaw], options, reference_mask=lips)
    carried = carry_uv(neutral, painted.frame_to_reference)
    used = neutral.uv[np.unique(neutral.face_uv)]
    uv_range = float(np.max(used.max(axis=0) - used.min(axis=0)))
    error = np.linalg.norm(carried - _vertex_uv(jaw), axis=1) / uv_range
    assert np.median(error) < 0.01
    assert np.mean(error[~lips] < 0.05) > 0.9
