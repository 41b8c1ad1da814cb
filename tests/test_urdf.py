"""The generated URDF is the analytical model: yourdfpy and Pinocchio against
app.design.kinematics and
app.model.statics, for the paper's design and random valid designs; plus the files themselves.

Tolerances (from the issue, not loosened): positions 1e-9 m, torques 1e-6 N*mm = 1e-9 N*m. Both
sides compose the same ~10 rotations and translations of <= 0.6 m in float64, so the expected
disagreement is rounding, ~1e-15 m and ~1e-14 N*m (measured: <= 8e-16 m, <= 8e-15 N*m); the
issue's bounds leave six orders of margin while any wrong sign, axis, offset or baked angle
moves points by millimetres and torques by N*mm.
"""

from __future__ import annotations

import shutil
import subprocess
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import helpers_model as ref
import numpy as np
import pinocchio as pin
import pytest
import trimesh
import yourdfpy

from app import Design, DesignError
from app.design.kinematics import end_effector, forward, theta_rad
from app.export.urdf import (
    ACTUATED_JOINTS,
    BASE_LINK,
    FRAME_LINKS,
    MESH_DIR,
    ROOT_LINK,
    URDF_NAME,
    T_world_base,
    urdf_xml,
    write_urdf_folder,
)
from app.export.urdf.mannequin import Proportions, body_mesh
from app.model.statics import holding_torques

POS_TOL_M = 1e-9
TORQUE_TOL_NM = 1e-9  # = 1e-6 N*mm
N_POSES = 1000
N_RANDOM_DESIGNS = 5
SEED = 3
REPO = Path(__file__).resolve().parent.parent
COMMITTED = REPO / "urdf"
MOV3_END_DEG = (0.0, -15.0, -5.0, 15.0, -45.0, -100.0)


def random_designs(n: int, seed: int = SEED) -> list[Design]:
    """Valid designs with every length and mass scaled by 0.7..1.3; the last two also move the
    initial angles (so the baked joint origins are exercised away from the paper's values)."""
    rng = np.random.default_rng(seed)
    paper = Design.paper()
    out: list[Design] = []
    while len(out) < n:
        ch = {k: getattr(paper, k) * rng.uniform(0.7, 1.3) for k in _SCALED}
        if len(out) >= n - 2:
            ch["theta0_deg"] = [t + rng.uniform(-10, 10) for t in paper.theta0_deg]
        try:
            out.append(paper.replace(**{k: v for k, v in ch.items()}))
        except DesignError:
            continue
    return out


_SCALED = ("l1", "r1", "r2", "r3", "l4", "l5", "m1", "m2")
DESIGNS = [Design.paper(), *random_designs(N_RANDOM_DESIGNS), ref.loaded_design()]
IDS = ["paper", *[f"random{i}" for i in range(N_RANDOM_DESIGNS)], "loaded"]


def increments(design: Design, n: int = N_POSES, seed: int = SEED) -> np.ndarray:
    """(n, 6) rad: zero (the initial pose), Mov 3's end, the 64 corners of Table 2's range box,
    then uniform samples inside it."""
    lo, hi = np.radians(design.dtheta_min_deg), np.radians(design.dtheta_max_deg)
    corners = np.array(np.meshgrid(*[[0.0, 1.0]] * 6, indexing="ij")).reshape(6, -1).T
    u = np.random.default_rng(seed).random((n - 66, 6))
    fixed = np.array([np.zeros(6), np.radians(MOV3_END_DEG)])
    return np.concatenate([fixed, lo + np.concatenate([corners, u]) * (hi - lo)])


@pytest.fixture(scope="module")
def folders(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("urdf")
    return {i: write_urdf_folder(d, root / i) for i, d in zip(IDS, DESIGNS, strict=True)}


@pytest.mark.parametrize("idx", range(len(DESIGNS)), ids=IDS)
def test_yourdfpy_frames_equal_the_model(folders, idx):
    design = DESIGNS[idx]
    robot = yourdfpy.URDF.load(folders[IDS[idx]], build_scene_graph=True, load_meshes=False)
    assert tuple(robot.actuated_joint_names) == ACTUATED_JOINTS
    dq = increments(design)
    kin = forward(design, theta_rad(design, dq))
    Q_closed_form = end_effector(design, theta_rad(design, dq))
    T_wb = T_world_base(design)
    T_bw = np.linalg.inv(T_wb)
    mm = 1e-3
    com_local = {
        "human_r_upper_arm": np.array([0, 0, design.a4 * mm, 1]),
        "human_r_forearm": np.array([0, 0, design.a5 * mm, 1]),
    }
    err = {"frames": 0.0, "Q": 0.0, "S": 0.0, "elbow": 0.0, "com": 0.0, "base": 0.0}
    for k in range(len(dq)):
        robot.update_cfg(dict(zip(ACTUATED_JOINTS, dq[k], strict=True)))

        def T_base(link: str) -> np.ndarray:  # noqa: N802
            return T_bw @ robot.get_transform(link, ROOT_LINK)

        frames = np.stack([T_base(name) for name in FRAME_LINKS])
        err["frames"] = max(err["frames"], np.abs(frames - kin.T_base_frame[k]).max())
        err["Q"] = max(err["Q"], np.abs(frames[5, :3, 3] - Q_closed_form[k]).max())
        for link in ("human_r_shoulder", "human_r_upper_arm"):
            err["S"] = max(err["S"], np.abs(T_base(link)[:3, 3] - kin.S[k]).max())
        T_fa = T_base("human_r_forearm")
        err["elbow"] = max(err["elbow"], np.abs(T_fa[:3, 3] - kin.elbow[k]).max())
        com_arm = (T_base("human_r_upper_arm") @ com_local["human_r_upper_arm"])[:3]
        com_fa = (T_fa @ com_local["human_r_forearm"])[:3]
        err["com"] = max(
            err["com"],
            np.abs(com_arm - kin.com_arm[k]).max(),
            np.abs(com_fa - kin.com_forearm[k]).max(),
        )
        err["base"] = max(
            err["base"], np.abs(robot.get_transform(BASE_LINK, ROOT_LINK) - T_wb).max()
        )
    bad = {key: v for key, v in err.items() if not v <= POS_TOL_M}
    assert not bad, f"max |URDF - model| above {POS_TOL_M} m: {bad}"


@pytest.mark.parametrize("idx", range(len(DESIGNS)), ids=IDS)
def test_pinocchio_gravity_equals_holding_torques(folders, idx):
    design = DESIGNS[idx]
    model = pin.buildModelFromUrdf(str(folders[IDS[idx]]), mimic=True)
    assert model.nq == 6 and model.nv == 6, f"nq = {model.nq}: the mimic joints must not add DoFs"
    data = model.createData()
    iq = [model.idx_qs[model.getJointId(name)] for name in ACTUATED_JOINTS]
    iv = [model.idx_vs[model.getJointId(name)] for name in ACTUATED_JOINTS]
    # the model carries exactly the human m1 + m2 and the design's device masses and payload
    total_mass = sum(inertia.mass for inertia in model.inertias)
    device = design.payload_kg + sum(getattr(design, f"link{i}_kg") for i in range(1, 6))
    if design.motor_masses:
        device += sum(ref.catalogue_motor_masses().values())
    assert abs(total_mass - (design.m1 + design.m2 + device)) < 1e-12
    dq = increments(design)
    theta = theta_rad(design, dq)
    tau_model = holding_torques(design, theta)
    kin = forward(design, theta)
    T_wb = T_world_base(design)
    frame_ids = [model.getFrameId(name) for name in FRAME_LINKS]
    worst_tau, worst_pos = 0.0, 0.0
    for k in range(len(dq)):
        q = np.zeros(model.nq)
        q[iq] = dq[k]
        g = pin.computeGeneralizedGravity(model, data, q)[iv]
        worst_tau = max(worst_tau, np.abs(g - tau_model[k]).max())
        pin.framesForwardKinematics(model, data, q)
        for i, fid in enumerate(frame_ids):
            T = data.oMf[fid].homogeneous
            worst_pos = max(worst_pos, np.abs(T - T_wb @ kin.T_base_frame[k, i]).max())
    assert worst_tau <= TORQUE_TOL_NM, f"max |pinocchio - holding| = {worst_tau:.3e} N*m"
    assert worst_pos <= POS_TOL_M, f"max |pinocchio frames - model| = {worst_pos:.3e} m"


def test_joint_limits_are_table_2_and_parallelograms_are_mimic(folders):
    design = DESIGNS[0]
    root = ET.parse(folders["paper"]).getroot()
    joints = {j.get("name"): j for j in root.iter("joint")}
    for i, name in enumerate(ACTUATED_JOINTS):
        limit = joints[name].find("limit")
        assert float(limit.get("lower")) == pytest.approx(np.radians(design.dtheta_min_deg[i]))
        assert float(limit.get("upper")) == pytest.approx(np.radians(design.dtheta_max_deg[i]))
        assert joints[name].find("mimic") is None
    mimics = {
        name: (j.find("mimic").get("joint"), float(j.find("mimic").get("multiplier")))
        for name, j in joints.items()
        if j.find("mimic") is not None
    }
    assert mimics == {
        "R1_aux": ("R1", 1.0),
        "R1_coupler": ("R1", -1.0),
        "R4_aux": ("R4", 1.0),
        "R4_coupler": ("R4", -1.0),
    }


@pytest.mark.skipif(shutil.which("check_urdf") is None, reason="urdfdom's check_urdf is absent")
def test_check_urdf_accepts_it(folders):
    for path in (folders["paper"], COMMITTED / URDF_NAME):
        run = subprocess.run(["check_urdf", str(path)], capture_output=True, text=True)
        assert run.returncode == 0, run.stdout + run.stderr
        assert "Successfully Parsed XML" in run.stdout


def _visuals(urdf_path: Path) -> list[tuple[str, str, str]]:
    """(link, visual name, mesh filename) of every visual."""
    root = ET.parse(urdf_path).getroot()
    return [
        (link.get("name"), vis.get("name"), vis.find("geometry/mesh").get("filename"))
        for link in root.iter("link")
        for vis in link.iter("visual")
    ]


def test_every_mesh_exists_loads_and_is_relative(folders):
    path = folders["paper"]
    visuals = _visuals(path)
    assert len(visuals) >= 20
    links = {link for link, _, _ in visuals}
    names = [name for _, name, _ in visuals]
    # viser names scene nodes after visuals: a visual named like a link breaks the scene graph
    assert len(set(names)) == len(names) and not links & set(names)
    for _, _, filename in visuals:
        assert not Path(filename).is_absolute() and filename.startswith(f"{MESH_DIR}/")
        mesh = trimesh.load(path.parent / filename, force="mesh")
        assert len(mesh.faces) > 0 and mesh.is_watertight, filename
    total = sum(len(trimesh.load(path.parent / f, force="mesh").faces) for _, _, f in visuals)
    assert total < 20_000, f"{total} triangles: too many for software rendering"


def test_copied_folder_loads_elsewhere_with_meshes(folders, tmp_path, monkeypatch):
    src = folders["paper"].parent
    dst = tmp_path / "somewhere" / "else"
    shutil.copytree(src, dst)
    monkeypatch.chdir(tmp_path)
    # a str path: yourdfpy resolves relative meshes beside the URDF only for str (for a Path it
    # looks in the working directory; viser's ViserUrdf handles Path itself)
    robot = yourdfpy.URDF.load(str(dst / URDF_NAME), build_scene_graph=True, load_meshes=True)
    assert len(robot.scene.geometry) == len(_visuals(dst / URDF_NAME))
    assert all(len(g.faces) > 0 for g in robot.scene.geometry.values())


def test_viser_shows_it_without_errors(folders):
    import viser
    from viser.extras import ViserUrdf

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        robot = ViserUrdf(server, folders["paper"], root_node_name="/exo")
        assert tuple(robot.get_actuated_joint_names()) == ACTUATED_JOINTS
        robot.update_cfg(np.radians(MOV3_END_DEG))
    finally:
        server.stop()


def test_mannequin_stands_on_the_floor_with_s_on_its_shoulder():
    for h in (1.6, 1.8, 2.0):
        lo, hi = body_mesh(h).bounds
        assert abs(lo[2]) < 1e-3 and abs(hi[2] - h) < 1e-3, (h, lo, hi)
    design = Design.paper()
    S = (
        T_world_base(design)
        @ np.append(forward(design, theta_rad(design, np.zeros((1, 6)))).S[0], 1)
    )[:3]
    np.testing.assert_allclose(S, Proportions(1.8).right_shoulder, atol=1e-15)
    # base behind, medial to and below the right shoulder: on the wearer's back
    base = T_world_base(design)[:3, 3]
    assert base[0] < S[0] - 0.1 and base[1] > S[1] + 0.05 and base[2] < S[2] - 0.05


def test_regenerating_is_fast(tmp_path):
    """The browser app regenerates the folder when a slider moves l4, l5 or the height."""
    design = Design.paper().replace(l4=281.5, l5=240.5)
    t0 = time.perf_counter()
    write_urdf_folder(design, tmp_path, height_m=1.713)  # nothing cached for these values
    assert time.perf_counter() - t0 < 0.5


def test_committed_urdf_is_up_to_date(tmp_path):
    """urdf/ must be the generator's output for the paper design; refresh it with
    ``.venv/bin/python -m app.export.urdf``. Numbers are compared to 1e-12 (URDF) and 1e-6 m (STL
    stores float32), so a last-ulp difference between platforms' libm does not count."""
    fresh = write_urdf_folder(Design.paper(), tmp_path)
    hint = "urdf/ is stale: regenerate it with `.venv/bin/python -m app.export.urdf`"
    committed_meshes = sorted(p.name for p in (COMMITTED / MESH_DIR).glob("*.stl"))
    fresh_meshes = sorted(p.name for p in (tmp_path / MESH_DIR).glob("*.stl"))
    assert committed_meshes == fresh_meshes, hint
    _assert_same_xml(ET.parse(COMMITTED / URDF_NAME).getroot(), ET.parse(fresh).getroot(), hint)
    for name in fresh_meshes:
        a = trimesh.load(COMMITTED / MESH_DIR / name, force="mesh", process=False)
        b = trimesh.load(tmp_path / MESH_DIR / name, force="mesh", process=False)
        assert a.vertices.shape == b.vertices.shape, f"{hint} ({name})"
        assert np.abs(a.vertices - b.vertices).max() <= 1e-6, f"{hint} ({name})"


def _assert_same_xml(a: ET.Element, b: ET.Element, hint: str) -> None:
    assert a.tag == b.tag and sorted(a.attrib) == sorted(b.attrib), f"{hint}: <{a.tag}>"
    for key, va in a.attrib.items():
        vb = b.attrib[key]
        try:
            na, nb = np.array(va.split(), float), np.array(vb.split(), float)
        except ValueError:
            assert va == vb, f"{hint}: <{a.tag} {key}>"
            continue
        assert na.shape == nb.shape and np.allclose(na, nb, rtol=1e-12, atol=1e-12), (
            f"{hint}: <{a.tag} {key}> {va} != {vb}"
        )
    ca, cb = list(a), list(b)
    assert len(ca) == len(cb), f"{hint}: children of <{a.tag} {a.attrib.get('name', '')}>"
    for x, y in zip(ca, cb, strict=True):
        _assert_same_xml(x, y, hint)


def test_joint_efforts_are_those_of_the_motors_sized_for_the_design(tmp_path):
    """Efforts: the peak torque of the motor app.studies.sizing picks over Mov 1-3 (catalogue
    figures
    typed in from assets/actuators.json: FLA-11A-50FB 8.3 N*m, FLA-11A-100FB 11, FLA-14A-100FB
    28). A weaker R4 spring (k4 = 1.5 N/mm, Mov 1-3 needing 3.2 N*m continuous with the 1.25
    margin at R4-R5) moves R4-R5 from the FLA-11A-50FB (2.9 N*m continuous) to the 11A-100."""

    def efforts(design: Design) -> dict[str, float]:
        root = ET.fromstring(urdf_xml(design))
        return {
            j.get("name"): float(j.find("limit").get("effort"))
            for j in root.iter("joint")
            if j.get("name") in ACTUATED_JOINTS
        }

    paper = efforts(Design.paper())
    assert paper == {"R0": 0.0, "R1": 0.0, "R2": 28.0, "R3": 28.0, "R4": 8.3, "R5": 8.3}
    weak = efforts(Design.paper().replace(k4=1.5))
    assert (weak["R2"], weak["R4"], weak["R5"]) == (28.0, 11.0, 11.0)
