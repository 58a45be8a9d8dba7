"""The leaves' consistent mass on the seat and chassis coordinates (exleaf.geometry.leaf_mass)."""

import numpy as np
import pytest

from exleaf.errors import ExleafError
from exleaf.geometry.beam import seat_load_shapes
from exleaf.geometry.leaf_mass import leaf_mass
from exleaf.geometry.stack import Clamp, Leaf, SpringStack, load_spring
from exleaf.paths import data_dir

RHO = 7850.0


def _one_leaf(half_length=0.5, width=0.1, thickness=0.01):
    return SpringStack("uniform", (Leaf(half_length, width, thickness),), 1.5, 0.05, Clamp(0.0))


def test_uniform_simply_supported_beam_under_centre_load():
    """phi = 1 - 3 xi + 4 xi^3 on each half (xi = s / L, L the whole span): 17/35, 39/280, 33/140."""
    lm = leaf_mass(_one_leaf(), 0.5, 0.5, seat="pinned")
    M = RHO * 0.1 * 0.01 * 1.0
    assert lm.seat / M == pytest.approx(17 / 35, abs=1e-6)
    assert lm.coupling / M == pytest.approx(39 / 280, abs=1e-6)
    assert lm.chassis / M == pytest.approx(33 / 140, abs=1e-6)
    assert lm.front == pytest.approx(lm.rear, rel=1e-12)
    assert np.allclose(lm.matrix(), lm.matrix().T)


def test_uniform_clamped_seat_gives_the_cantilever_shape():
    """Clamped seat, no clamp length, one uniform leaf: each half a cantilever under a tip load,
    phi = 1 - (3 xi^2 - xi^3) / 2 (xi = s / l), int (1 - phi)^2 = 33/140 of the half's mass."""
    s = _one_leaf()
    (sf, phi, tail), _ = seat_load_shapes(0.5, 0.5, "clamped", 0.0, lambda x: 1.0 + 0.0 * x)
    xi = sf / 0.5
    assert np.max(np.abs(phi - (1 - (3 * xi**2 - xi**3) / 2))) < 1e-6
    assert tail == pytest.approx(-1.5 / 0.5, rel=1e-6)
    lm = leaf_mass(s, 0.5, 0.5, seat="clamped")  # the leaf's clamp half-length is 0: the same cantilevers
    m_half = RHO * 0.1 * 0.01 * 0.5
    assert lm.front[2] / m_half == pytest.approx(33 / 140, abs=1e-6)


def test_the_entries_add_up_to_the_leaves_mass():
    spring = load_spring(data_dir() / "springs" / "multileaf.json")
    mass = sum(RHO * lf.width * lf.thickness * 2 * lf.half_length for lf in spring.leaves)
    for seat in ("clamped", "pinned"):
        lm = leaf_mass(spring, 0.51, 0.478, seat=seat)
        assert lm.total == pytest.approx(mass, rel=1e-9)
        assert lm.seat > lm.chassis > lm.coupling > 0  # the short leaves sit near the seat
    # the clamp holds the centre: more of the mass moves with the seat than on a pinned seat
    assert leaf_mass(spring, 0.51, 0.478).seat > leaf_mass(spring, 0.51, 0.478, seat="pinned").seat


def test_an_overhang_beyond_the_hanger_moves_against_the_seat():
    """A leaf reaching beyond its hanger: phi < 0 there, so M_cc grows, M_sc shrinks."""
    short, long_ = leaf_mass(_one_leaf(0.5), 0.5, 0.5, "pinned"), leaf_mass(_one_leaf(0.6), 0.5, 0.5, "pinned")
    over = RHO * 0.1 * 0.01 * 0.2
    assert long_.total - short.total == pytest.approx(over, rel=1e-9)
    assert long_.chassis - short.chassis > over  # (1 - phi)^2 > 1 on the overhang
    assert long_.coupling < short.coupling


@pytest.mark.parametrize(
    "args, match",
    [
        (("spring", 0.5, 0.5), "SpringStack"),
        ((None, 0.7, 0.5), "does not reach"),
        ((None, -0.5, 0.5), "positive"),
        ((None, 0.5, 0.5, "fixed"), "seat must be"),
        ((None, 0.5, 0.5, "clamped", 10), "n must be"),
    ],
)
def test_bad_input_is_refused(args, match):
    spring = _one_leaf()
    args = tuple(spring if a is None else a for a in args)
    with pytest.raises(ExleafError, match=match):
        leaf_mass(*args)
