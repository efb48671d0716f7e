"""terrain.Tracks: a profile or a (left, right) pair, normalised once."""

from __future__ import annotations

import pytest

from leglab.errors import ModelError
from leglab.terrain import Tracks, flat, step


def test_one_profile_is_symmetric_and_a_pair_is_two_tracks():
    p, q = flat(), step(0.5, 0.01)
    one = Tracks.of(p)
    assert one.is_symmetric and one.left is p and one.right is p and one.profiles == (p,)
    assert one.description == p.description
    two = Tracks.of((p, q))
    assert not two.is_symmetric and two.profiles == (p, q) and two.description == f"{p.description} | {q.description}"
    assert Tracks.of(two) is two
    same = Tracks.of((p, p))  # a pair of one profile is still two tracks (the height field's seam)
    assert not same.is_symmetric and same.profiles == (p, p)


def test_a_tuple_that_is_not_a_pair_is_an_error():
    with pytest.raises(ModelError, match="pair"):
        Tracks.of((flat(), flat(), flat()))  # type: ignore[arg-type]
