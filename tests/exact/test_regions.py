"""lessonlib.exact.regions: exact and certified radii along the rays of a slice."""

from __future__ import annotations

import numpy as np
import pytest

from lessonlib import examples, lmi
from lessonlib.exact import regions, spectrum


def test_polygon_area_has_its_closed_form():
    angles = np.linspace(0, np.pi / 2, 5)
    reg = regions.SliceRegions(0, 1, angles, np.full(5, 2.0), {("sound", "kron"): np.ones(5)},
                               (0.0,))
    # both polygons are fans of triangles: area 0.5 r^2 sum sin(dtheta); ratio (1/2)^2
    assert reg.area_ratio(("sound", "kron")) == pytest.approx(0.25)
    x, y = reg.points(np.ones(5))
    np.testing.assert_allclose(x**2 + y**2, 1.0)


def test_sound_forms_lie_inside_the_exact_region_on_each_ray():
    ex = examples.repaired()
    reg = regions.slice_regions(ex.system, 0.0, 0, 2, n_rays=3,
                                forms=[("sound", "kron")], tol=1e-2)
    for th, exact, cert in zip(reg.angles, reg.exact, reg.certified[("sound", "kron")],
                               strict=True):
        d = np.array([np.cos(th), 0.0, np.sin(th)])
        assert exact == pytest.approx(float(spectrum.delay_margin(ex.system, d)))
        assert cert == pytest.approx(lmi.max_delay(ex.system, 0.0, d, "sound", "kron",
                                                   tol=1e-2))
        assert 0 < cert <= exact


def test_bad_slices_are_refused():
    s = examples.repaired().system
    with pytest.raises(ValueError, match="two different edges"):
        regions.slice_regions(s, 0.0, 1, 1)
    with pytest.raises(ValueError, match="n_rays"):
        regions.slice_regions(s, 0.0, 0, 1, n_rays=1)
    with pytest.raises(ValueError, match="mu"):
        regions.slice_regions(s, 1.0, 0, 1)


def test_many_rays_are_refused_with_their_estimate():
    with pytest.raises(ValueError, match=r"slice_regions: 64 rays.*allow_large=True"):
        regions.slice_regions(examples.repaired().system, 0.5, n_rays=64)
