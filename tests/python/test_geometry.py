"""lbfe.geometry: stack positions, unit cells and porosity formulas (mirrors microstructure.h;
tests/unit/test_geometry_python.cpp compares the two implementations number by number)."""

import math

import numpy as np
import pytest

from lbfe import geometry


def _solid_fraction_sampled(d, s, arrangement, samples=400_000, seed=3):
    """Monte Carlo solid fraction of the periodic unit cell (fibres unbounded along their axis)."""
    (lx, ly, lz), axes = geometry.stack_unit_cell(d, s, arrangement)
    rng = np.random.default_rng(seed)
    p = rng.random((samples, 3)) * np.array([lx, ly, lz])
    solid = np.zeros(samples, dtype=bool)
    period = np.array([lx, ly, lz])
    for f in axes:
        across = 1 - f.direction
        delta = p[:, [across, 2]] - np.array([f.centre[across], f.centre[2]])
        delta -= np.round(delta / period[[across, 2]]) * period[[across, 2]]  # nearest periodic image
        solid |= (delta**2).sum(axis=1) <= (0.5 * d) ** 2
    return solid.mean(), samples


@pytest.mark.parametrize("arrangement", geometry.ARRANGEMENTS)
@pytest.mark.parametrize("ratio", [1.0, 1.7, 3.0])
def test_unit_cell_porosity_matches_formula(arrangement, ratio):
    c, n = _solid_fraction_sampled(1.0, ratio, arrangement)
    exact = 1.0 - geometry.stack_porosity(1.0, ratio)
    sigma = math.sqrt(exact * (1 - exact) / n)
    assert abs(c - exact) < 5 * sigma, (c, exact, sigma)


def test_layers_touch_and_alternate():
    axes = geometry.stack_fibre_axes(2.0, 5.0, 8, "staggered", fibres_per_layer=3, z0=1.0)
    assert len(axes) == 24
    for f in axes:
        assert f.direction == f.layer % 2
        assert f.centre[2] == pytest.approx(1.0 + (f.layer + 0.5) * 2.0)
        assert f.centre[f.direction] == pytest.approx(7.5)  # middle of the in-plane period 3 s
    offsets = [geometry.layer_offset("staggered", 4.0, layer) for layer in range(8)]
    assert offsets == [1.0, 1.0, 3.0, 3.0, 1.0, 1.0, 3.0, 3.0]
    assert {geometry.layer_offset("inline", 4.0, layer) for layer in range(8)} == {2.0}
    assert geometry.period_layers("inline") == 2 and geometry.period_layers("staggered") == 4


def test_inversions_and_cells():
    s = geometry.stack_spacing_for_porosity(3.0, 0.8)
    assert geometry.stack_porosity(3.0, s) == pytest.approx(0.8, abs=1e-14)
    d = geometry.stack_diameter_for_porosity(20.0, 0.6)
    assert geometry.stack_porosity(d, 20.0) == pytest.approx(0.6, abs=1e-14)
    a = geometry.simple_cubic_radius(40.0, 0.125)
    assert 4 / 3 * math.pi * a**3 / 40.0**3 == pytest.approx(0.125, rel=1e-12)
    assert geometry.simple_cubic_side(a, 0.125) == pytest.approx(40.0, rel=1e-12)
    a = geometry.square_array_radius(50.0, 0.3)
    assert math.pi * a**2 / 2500.0 == pytest.approx(0.3, rel=1e-12)
    assert geometry.square_array_side(a, 0.3) == pytest.approx(50.0, rel=1e-12)


@pytest.mark.parametrize("call", [
    lambda: geometry.stack_fibre_axes(2.0, 1.0, 3, "inline"),
    lambda: geometry.stack_fibre_axes(1.0, 2.0, 0, "inline"),
    lambda: geometry.stack_fibre_axes(1.0, 2.0, 3, "woven"),
    lambda: geometry.stack_spacing_for_porosity(1.0, 0.2),
    lambda: geometry.simple_cubic_radius(10.0, 0.6),
    lambda: geometry.square_array_radius(10.0, 0.8),
])
def test_bad_parameters_raise(call):
    with pytest.raises(ValueError):
        call()
