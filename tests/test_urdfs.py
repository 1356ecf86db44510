"""The shipped robot and the URDF test fixtures: generated, loadable, physically sensible."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pinocchio as pin
import pytest

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "scripts" / "make_urdfs.py"
ROBOTS = ROOT / "robots"
DATA = ROOT / "tests" / "data"
PLANAR = ROBOTS / "planar_4dof.urdf"
SPATIAL = DATA / "spatial_chain.urdf"

PRISMATIC = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}


def load_script() -> ModuleType:
    spec = importlib.util.spec_from_file_location("make_urdfs", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def make_urdfs() -> ModuleType:
    return load_script()


def mass_matrix(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """M(q) from CRBA, upper triangle mirrored (CRBA only guarantees the upper triangle)."""
    M = pin.crba(model, model.createData(), q).copy()
    return np.triu(M) + np.triu(M, 1).T


def mass_matrix_by_rnea(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """M(q) column by column from inverse dynamics: tau(q, 0, e_i) - tau(q, 0, 0)."""
    data = model.createData()
    v = np.zeros(model.nv)
    g = pin.rnea(model, data, q, v, np.zeros(model.nv)).copy()
    cols = [pin.rnea(model, data, q, v, e).copy() - g for e in np.eye(model.nv)]
    return np.column_stack(cols)


def random_configurations(model: pin.Model, n: int = 5, seed: int = 0) -> list[np.ndarray]:
    pin.seed(seed)
    np.random.seed(seed)
    return [pin.randomConfiguration(model) for _ in range(n)]


def frame_position(model: pin.Model, name: str, q: np.ndarray) -> np.ndarray:
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId(name)].translation.copy()


# --------------------------------------------------------------------------------------------
# (a) the committed files are what the generator produces
# --------------------------------------------------------------------------------------------


def test_committed_files_match_generator(make_urdfs: ModuleType) -> None:
    generated = make_urdfs.generate()
    assert set(generated) == {
        "robots/planar_4dof.urdf",
        "tests/data/spatial_chain.urdf",
        "tests/data/massless.urdf",
        "tests/data/not_redundant.urdf",
        "tests/data/missing_mesh.urdf",
        "tests/data/malformed.urdf",
    }
    for rel, content in generated.items():
        assert (ROOT / rel).read_bytes() == content, f"{rel} differs: run scripts/make_urdfs.py"


def test_generator_is_deterministic(make_urdfs: ModuleType) -> None:
    assert make_urdfs.generate() == load_script().generate()


def test_check_flag_passes_on_committed_files() -> None:
    result = subprocess.run(
        [sys.executable, str(SCRIPT), "--check"], capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_check_reports_a_differing_file(make_urdfs: ModuleType, tmp_path: Path) -> None:
    make_urdfs.write(tmp_path)
    assert make_urdfs.check(tmp_path) == []
    target = tmp_path / "tests" / "data" / "massless.urdf"
    target.write_bytes(target.read_bytes() + b"\n")
    (tmp_path / "robots" / "planar_4dof.urdf").unlink()
    assert make_urdfs.check(tmp_path) == ["robots/planar_4dof.urdf", "tests/data/massless.urdf"]


# --------------------------------------------------------------------------------------------
# (b) the planar 4-dof arm of the paper
# --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def planar() -> pin.Model:
    return pin.buildModelFromUrdf(str(PLANAR))


def test_planar_dimensions_and_names(planar: pin.Model) -> None:
    assert planar.name == "planar_4dof"
    assert planar.nq == planar.nv == 4
    assert [planar.names[i] for i in range(1, planar.njoints)] == [
        "joint1",
        "joint2",
        "joint3",
        "joint4",
    ]
    assert all(planar.joints[i].shortname() == "JointModelRZ" for i in range(1, 5))
    for name in ("base", "link1", "link2", "link3", "link4", "ee_joint", "ee"):
        assert planar.existFrame(name), name
    np.testing.assert_allclose(planar.lowerPositionLimit, -np.pi, atol=1e-12)
    np.testing.assert_allclose(planar.upperPositionLimit, np.pi, atol=1e-12)
    np.testing.assert_allclose(planar.effortLimit, 1000.0)
    np.testing.assert_allclose(planar.velocityLimit, 10.0)


def test_planar_forward_kinematics(planar: pin.Model) -> None:
    np.testing.assert_allclose(frame_position(planar, "ee", np.zeros(4)), [4, 0, 0], atol=1e-12)
    q = np.array([np.pi / 2, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(frame_position(planar, "ee", q), [0, 4, 0], atol=1e-12)
    q = np.array([0.3, -1.1, 0.7, 2.0])
    angles = np.cumsum(q)
    expected = [np.cos(angles).sum(), np.sin(angles).sum(), 0.0]
    np.testing.assert_allclose(frame_position(planar, "ee", q), expected, atol=1e-12)


def test_planar_moves_in_the_plane(planar: pin.Model) -> None:
    data = planar.createData()
    for q in random_configurations(planar):
        pin.framesForwardKinematics(planar, data, q)
        for frame in data.oMf:
            assert abs(frame.translation[2]) < 1e-12


def test_planar_inertias(planar: pin.Model) -> None:
    r, length, m = 0.05, 1.0, 1.0
    expected = np.diag(
        [m * r**2 / 2, m * (3 * r**2 + length**2) / 12, m * (3 * r**2 + length**2) / 12]
    )
    for i in range(1, 5):
        inertia = planar.inertias[i]
        assert inertia.mass == pytest.approx(1.0)
        np.testing.assert_allclose(inertia.lever, [0.5, 0, 0], atol=1e-12)
        np.testing.assert_allclose(inertia.inertia, expected, atol=1e-12)
    data = planar.createData()
    assert pin.computeTotalMass(planar) == pytest.approx(4.0)
    pin.forwardKinematics(planar, data, np.zeros(4))
    np.testing.assert_allclose(data.oMi[1].act(planar.inertias[1].lever), [0.5, 0, 0], atol=1e-12)
    com = pin.centerOfMass(planar, data, np.zeros(4))
    np.testing.assert_allclose(com, [2, 0, 0], atol=1e-12)


def test_planar_geometry(planar: pin.Model) -> None:
    collision = pin.buildGeomFromUrdf(
        planar, str(PLANAR), pin.GeometryType.COLLISION, package_dirs=str(ROBOTS)
    )
    visual = pin.buildGeomFromUrdf(
        planar, str(PLANAR), pin.GeometryType.VISUAL, package_dirs=str(ROBOTS)
    )
    assert collision.ngeoms == 4
    assert visual.ngeoms >= 4
    # one collision cylinder per moving link, attached to that link's joint
    assert sorted(g.parentJoint for g in collision.geometryObjects) == [1, 2, 3, 4]
    data = planar.createData()
    gdata = pin.GeometryData(collision)
    pin.updateGeometryPlacements(planar, data, collision, gdata, np.zeros(4))
    centres = sorted(p.translation[0] for p in gdata.oMg)
    np.testing.assert_allclose(centres, [0.5, 1.5, 2.5, 3.5], atol=1e-12)


def test_planar_mass_matrix_spd(planar: pin.Model) -> None:
    for q in random_configurations(planar):
        M = mass_matrix(planar, q)
        np.testing.assert_allclose(M, M.T, atol=1e-12)
        np.testing.assert_allclose(M, mass_matrix_by_rnea(planar, q), atol=1e-10)
        assert np.linalg.eigvalsh(M).min() > 1e-6


# --------------------------------------------------------------------------------------------
# (c) the test fixtures
# --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def spatial() -> pin.Model:
    return pin.buildModelFromUrdf(str(SPATIAL))


def test_spatial_chain_structure(spatial: pin.Model) -> None:
    assert spatial.nv == 6
    assert spatial.nq > spatial.nv  # the continuous joint has (cos, sin) coordinates
    shortnames = [spatial.joints[i].shortname() for i in range(1, spatial.njoints)]
    assert any(name in PRISMATIC for name in shortnames)
    assert any("P" in name.removeprefix("JointModel") for name in shortnames)
    assert "JointModelRevoluteUnaligned" in shortnames
    assert spatial.existFrame("tool")
    assert spatial.frames[spatial.getFrameId("mid_fixed")].type == pin.FrameType.FIXED_JOINT
    assert all(spatial.inertias[i].mass > 0 for i in range(1, spatial.njoints))


def test_spatial_chain_mass_matrix_spd(spatial: pin.Model) -> None:
    for q in random_configurations(spatial):
        M = mass_matrix(spatial, q)
        np.testing.assert_allclose(M, mass_matrix_by_rnea(spatial, q), atol=1e-10)
        assert np.linalg.eigvalsh(M).min() > 1e-6


def test_spatial_chain_redundant_and_regular_at_neutral(spatial: pin.Model) -> None:
    data = spatial.createData()
    q = pin.neutral(spatial)
    J = pin.computeFrameJacobian(
        spatial, data, q, spatial.getFrameId("tool"), pin.LOCAL_WORLD_ALIGNED
    )[:3]
    assert J.shape == (3, 6)
    assert np.linalg.svd(J, compute_uv=False).min() > 0.1


def test_spatial_chain_geometry(spatial: pin.Model) -> None:
    for kind in (pin.GeometryType.COLLISION, pin.GeometryType.VISUAL):
        geom = pin.buildGeomFromUrdf(spatial, str(SPATIAL), kind, package_dirs=str(DATA))
        assert geom.ngeoms >= 8  # base, link1..6, the flange (and the tool tip)


def test_massless_mass_matrix_is_singular() -> None:
    model = pin.buildModelFromUrdf(str(DATA / "massless.urdf"))
    assert model.nv == 4
    for q in random_configurations(model):
        eig = np.linalg.eigvalsh(mass_matrix(model, q))
        assert eig.min() <= 1e-12 * eig.max()
        assert np.linalg.matrix_rank(mass_matrix(model, q), tol=1e-12 * eig.max()) == 2


def test_not_redundant_has_two_dof() -> None:
    model = pin.buildModelFromUrdf(str(DATA / "not_redundant.urdf"))
    assert model.nq == model.nv == 2
    assert model.existFrame("ee")


def test_missing_mesh_model_loads_but_geometry_does_not() -> None:
    path = DATA / "missing_mesh.urdf"
    model = pin.buildModelFromUrdf(str(path))
    assert model.nv == 3
    with pytest.raises((ValueError, RuntimeError), match="does_not_exist"):
        pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.COLLISION, package_dirs=str(DATA))


def test_malformed_does_not_parse() -> None:
    with pytest.raises((ValueError, RuntimeError)):
        pin.buildModelFromUrdf(str(DATA / "malformed.urdf"))
