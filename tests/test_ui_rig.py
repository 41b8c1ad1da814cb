"""The rig that moves one joint at a time shows the same link poses as yourdfpy's own forward
kinematics of the URDF (an independent route), whichever joints were moved in whichever order."""

from __future__ import annotations

import numpy as np
import pytest
import viser
import yourdfpy

from app import Design
from app.export.urdf import ACTUATED_JOINTS, write_urdf_folder
from app.ui.rig import UrdfRig


@pytest.fixture
def rig(tmp_path):
    """A fresh rig per test, and yourdfpy's model of the same URDF as the reference."""
    path = write_urdf_folder(Design.paper(), tmp_path / "u")
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        yield UrdfRig(server.scene, path), yourdfpy.URDF.load(str(path))
    finally:
        server.stop()


def test_single_joint_moves_match_yourdfpy(rig):
    r, ref = rig
    assert r.actuated == ACTUATED_JOINTS
    rng = np.random.default_rng(3)
    q = np.zeros(6)
    r.set_all(q)
    for _ in range(30):
        i = int(rng.integers(0, 6))
        q[i] = rng.uniform(-1.2, 1.2)
        r.set(i, q[i])  # only this joint (and its mimic joints) is sent
        ref.update_cfg(q)
        for link in ref.link_map:
            if link == ref.base_link:
                continue
            np.testing.assert_allclose(
                r.link_pose(link), ref.get_transform(link, ref.base_link), atol=1e-9
            )
