"""Tests of vffnull.viz.plots.save_figures on a synthetic run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vffnull.errors import VffnullError
from vffnull.viz.plots import save_figures

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
EXPECTED = [
    "task_x.png",
    "task_y.png",
    "tracking_error.png",
    "joint_angles.png",
    "field_torque.png",
    "clearance.png",
    "summary.png",
]


def make_series(
    T: int = 200, n: int = 4, m: int = 2, n_links: int = 4, n_obstacles: int = 1
) -> dict:
    """A synthetic run: a circular reference tracked with a small, decaying error."""
    t = np.linspace(0.0, 4.0, T)
    x_ref = np.stack([0.5 + 0.1 * np.cos(t), 0.2 + 0.1 * np.sin(t)], axis=1)[:, :m]
    x = x_ref + 1e-6 * np.exp(-t)[:, None]
    joint_angles = np.stack([0.3 * np.sin(t + j) for j in range(n)], axis=1)
    clearance = np.array(
        [0.3 - 0.05 * k + 0.1 * np.sin(t + k) for k in range(n_links)], dtype=float
    ).T.reshape(T, n_links)
    return {
        "t": t,
        "q": joint_angles.copy(),
        "joint_angles": joint_angles,
        "v": np.gradient(joint_angles, t, axis=0),
        "tau": np.cos(t)[:, None] * np.ones((1, n)),
        "tau_e": np.stack([np.exp(-((t - 2.0 - 0.1 * j) ** 2)) for j in range(n)], axis=1),
        "x": x,
        "x_ref": x_ref,
        "clearance": clearance,
        "link_names": np.array([f"link{k}" for k in range(n_links)]),
        "joint_names": np.array([f"joint{j}" for j in range(n)]),
        "obstacle_position": np.tile(np.array([0.6, 0.3, 0.0]), (T, n_obstacles, 1)),
    }


def read_png(path: Path) -> np.ndarray:
    """Check the PNG signature and return the decoded image."""
    import matplotlib.image as mpimg

    assert path.read_bytes()[:8] == PNG_SIGNATURE, path
    image = np.asarray(mpimg.imread(path))
    assert image.ndim == 3
    assert image.shape[1] > 400, (path, image.shape)
    return image


def test_writes_all_figures(tmp_path: Path) -> None:
    out = tmp_path / "figures" / "run"  # created if missing
    paths = save_figures(make_series(), out, task_axes="xy", eta0=0.15, title="synthetic")
    assert [p.name for p in paths] == EXPECTED
    for name in EXPECTED:
        path = out / name
        assert path.is_file(), name
        read_png(path)
    clearance = read_png(out / "clearance.png")
    assert float(np.std(clearance[..., :3])) > 0.0


def test_no_obstacles(tmp_path: Path) -> None:
    series = make_series()
    series["clearance"] = np.full_like(series["clearance"], np.inf)
    paths = save_figures(series, tmp_path, task_axes="xy", eta0=None)
    assert [p.name for p in paths] == EXPECTED
    for path in paths:
        read_png(path)

    series = make_series(n_links=0, n_obstacles=0)
    assert series["clearance"].shape == (200, 0)
    paths = save_figures(series, tmp_path / "no_links", task_axes="xy", eta0=0.1)
    for path in paths:
        read_png(path)


def test_missing_key_is_named(tmp_path: Path) -> None:
    series = make_series()
    del series["tau_e"]
    with pytest.raises(VffnullError, match=r"tau_e.*\(T, n\)"):
        save_figures(series, tmp_path, task_axes="xy", eta0=0.15)


def test_inconsistent_length_is_named(tmp_path: Path) -> None:
    series = make_series()
    series["x_ref"] = series["x_ref"][:-1]
    with pytest.raises(VffnullError, match=r"x_ref.*\(T, m\) = \(200, 2\)"):
        save_figures(series, tmp_path, task_axes="xy", eta0=0.15)


def test_task_axes_must_match_components(tmp_path: Path) -> None:
    with pytest.raises(VffnullError, match="task_axes"):
        save_figures(make_series(), tmp_path, task_axes="xyz", eta0=0.15)


def test_the_log_axis_has_readable_labels() -> None:
    """Mathtext is off in the figures (user names keep their "$"), so the log panel's tick
    labels must be plain numbers, not "$\\mathdefault{10^{-3}}$"."""
    import matplotlib.pyplot as plt

    from vffnull.viz.plots.figures import STYLE
    from vffnull.viz.plots.panels import _plot_error_log
    from vffnull.viz.plots.series import _Series

    series = make_series()
    series["x"] = series["x_ref"] + np.exp(-4.0 * series["t"])[:, None]  # 1 to 1e-7 m
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots()
        try:
            _plot_error_log(ax, _Series(series, "xy"))
            fig.canvas.draw()
            labels = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
        finally:
            plt.close(fig)
    assert len(labels) >= 3, labels
    assert not any("$" in t or "mathdefault" in t for t in labels), labels
    assert all(float(t.replace("\u2212", "-")) > 0 for t in labels), labels  # (unicode minus)


def _drawn(series: dict, panel: str) -> tuple[list[str], list[str], list[str], str]:
    """Draw one panel of ``vffnull.viz.plots.panels`` on the series: its y tick labels (major
    and minor, non-empty), its lines' labels, their markers, and its title."""
    import matplotlib.pyplot as plt

    from vffnull.viz.plots import panels
    from vffnull.viz.plots.figures import STYLE
    from vffnull.viz.plots.series import _Series

    with plt.rc_context(STYLE):
        fig, ax = plt.subplots()
        try:
            getattr(panels, panel)(ax, _Series(series, "xy"))
            fig.canvas.draw()
            ticks = [
                t.get_text()
                for t in [*ax.get_yticklabels(), *ax.get_yticklabels(minor=True)]
                if t.get_text()
            ]
            lines = [str(line.get_label()) for line in ax.get_lines()]
            markers = [str(line.get_marker()) for line in ax.get_lines()]
            return ticks, lines, markers, ax.get_title()
        finally:
            plt.close(fig)


def test_a_log_axis_within_a_decade_still_has_numbers() -> None:
    """An error between 1.8 and 5.8 m (a diverged run) spans no power of 10: the minor ticks
    are labelled then."""
    series = make_series()
    series["x"] = series["x_ref"] + np.linspace(1.8, 5.8, len(series["t"]))[:, None] / np.sqrt(2)
    ticks, *_ = _drawn(series, "_plot_error_log")
    assert len(ticks) >= 2, ticks
    assert all(1.0 <= float(t.replace("\u2212", "-")) <= 10.0 for t in ticks), ticks


def test_a_set_point_reference_is_marked_on_the_tip_path() -> None:
    series = make_series()
    _, lines, markers, _ = _drawn(series, "_plot_tip_path")
    assert lines[1] == "reference" and markers[1] == "None"  # a moving reference: a line
    series["x_ref"] = np.tile(series["x_ref"][0], (len(series["t"]), 1))
    _, lines, markers, _ = _drawn(series, "_plot_tip_path")
    assert lines[1] == "reference (set point)" and markers[1] == "+"


def test_the_joint_angle_title_says_what_is_drawn() -> None:
    series = make_series()  # angles within +-0.3 rad
    series["joint_limits"] = np.array([[-0.4, 0.4], [-0.4, 0.4], [-3.0, 3.0], [-3.0, 0.1]])
    *_, title = _drawn(series, "_plot_joint_angles")
    assert title == "Joint angles (dashed: limits; filled: beyond)"  # joint 4 beyond 0.1
    series["joint_limits"] = np.full((4, 2), [-3.0, 3.0])
    *_, title = _drawn(series, "_plot_joint_angles")
    assert title == "Joint angles (limits out of view)"
