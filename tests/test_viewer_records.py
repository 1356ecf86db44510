"""The viewer's records (viewer/data.py, viewer/overlays.py) are read-only and own their arrays."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from browser import planar_models

from vffnull.errors import StateError
from vffnull.viz.viewer import ObstacleShape, ObstacleTrack, OverlayFrame, Overlays, ReplayData


def test_obstacle_records_normalise_and_are_read_only() -> None:
    box = ObstacleShape("b", "box", None, None, [1, 2, 3])  # type: ignore[arg-type]
    assert box.size == (1.0, 2.0, 3.0) and all(type(s) is float for s in box.size)
    np.testing.assert_allclose(box.half_extent(), [0.5, 1.0, 1.5])
    with pytest.raises(AttributeError):
        box.name = "c"  # type: ignore[misc]
    with pytest.raises(AttributeError):
        box.extra = 1  # type: ignore[attr-defined]
    given = [[0, 0, 0], [1, 2, 3]]
    track = ObstacleTrack("s", "sphere", 0.1, None, None, given)
    assert track.positions.dtype == np.float64 and not track.positions.flags.writeable
    given[1][0] = 9
    assert track.positions[1, 0] == 1.0
    assert "ObstacleTrack('s', 'sphere', radius=0.1" in repr(track)
    with pytest.raises(StateError, match=r"s\.positions has non-finite entries"):
        ObstacleTrack("s", "sphere", 0.1, None, None, [[0.0, np.nan, 0.0]])


def test_overlay_records_own_read_only_finite_arrays() -> None:
    wl = np.full((2, 2, 3), np.nan)
    wl[:, 0] = 1.0
    act = np.array([[True, False], [True, False]])
    ov = Overlays(wl, wl, np.zeros((2, 2, 3)), act, ["a", "b"])
    assert ov.pair_names == ("a", "b")
    act[0, 1] = True
    wl[0, 0] = 5.0
    assert not ov.active[0, 1] and ov.witness_link[0, 0, 0] == 1.0
    for arr in (ov.witness_link, ov.witness_obstacle, ov.force, ov.active):
        assert not arr.flags.writeable
    assert np.all(np.isfinite(ov.witness_obstacle))
    with pytest.raises(AttributeError):
        ov.active = act  # type: ignore[misc]
    fr = OverlayFrame([[np.nan, 0, 0]], [[0, 0, 0]], [[0, 0, 0]], [1])
    assert fr.active.dtype == np.bool_ and fr.active.tolist() == [True]
    assert fr.witness_link.tolist() == [[0.0, 0.0, 0.0]]
    for arr in (fr.witness_link, fr.witness_obstacle, fr.force, fr.active):
        assert not arr.flags.writeable
    with pytest.raises(StateError, match=r"OverlayFrame\.force must have shape \(1, 3\)"):
        OverlayFrame([[0, 0, 0]], [[0, 0, 0]], np.zeros((2, 3)), [True])


def test_replay_data_normalises_its_inputs(tmp_path: Path) -> None:
    model, visual = planar_models(tmp_path)
    t = [0, 1, 2]
    q = np.zeros((3, model.nq))
    track = ObstacleTrack("s", "sphere", 0.1, None, None, np.zeros((3, 3)))
    rd = ReplayData(model, visual, t, q, [track], reference=[[0, 0, 0]] * 3, title="x")
    assert rd.t.dtype == np.float64 and rd.duration == 2.0
    assert rd.obstacles == (track,) and rd.overlays is None and rd.title == "x"
    assert rd.reference is not None and rd.reference.dtype == np.float64
    q[0, 0] = 1.0
    assert rd.q[0, 0] == 0.0
    for arr in (rd.t, rd.q, rd.reference):
        assert not arr.flags.writeable
    with pytest.raises(AttributeError):
        rd.title = "y"  # type: ignore[misc]
    assert ReplayData(model, visual, t, q).reference is None
