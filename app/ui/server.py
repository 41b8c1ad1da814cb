"""The browser prototype: a viser server with sliders, live readouts, workspace and movements.

One prototype is shared by every tab (see ``state.py``); all callbacks run under one lock.
"""

from __future__ import annotations

import html
import io
import threading
import time
import zipfile
from pathlib import Path

import numpy as np
import viser

from .. import workspace as ws
from ..actuators import load_catalogue, motor_use
from ..body import BODY_MASS_RANGE_KG, HEIGHT_RANGE_M, PRESETS
from ..design import Design, DesignError
from ..model import evaluate
from ..movements import TrajectoryError, parse_trajectory_csv
from ..report import evaluate_movements
from . import readouts
from .playback import Player
from .scene import RAMP_CSS, Scene, ramp_colors
from .state import PrototypeState
from .tools import DesignTools

JOINT_LABELS = {j: f"{j} · {w}" for j, w in readouts.JOINT_WORDS.items()}

# (field, label, min, max, step) of the spring and body sliders, in the design's units.
SPRING_SLIDERS = {
    "R1": (
        ("b1", "b1 · along link, mm", 5.0, 200.0, 0.5),
        ("c1", "c1 · anchor height, mm", 5.0, 120.0, 0.5),
        ("d01", "d01 · free length, mm", 0.0, 200.0, 0.5),
    ),
    "R4": (
        ("b4", "b4 · along arm, mm", 5.0, 300.0, 0.5),
        ("c4", "c4 · anchor height, mm", 5.0, 120.0, 0.5),
        ("d04", "d04 · free length, mm", 0.0, 200.0, 0.5),
    ),
    "R5": (
        ("b5", "b5 · along forearm, mm", 5.0, 250.0, 0.5),
        ("c5", "c5 · anchor height, mm", 5.0, 120.0, 0.5),
        ("d05", "d05 · free length, mm", 0.0, 200.0, 0.5),
    ),
}
BODY_SLIDERS = (
    ("m1", "m1 · upper arm mass, kg", 0.5, 6.0, 0.05),
    ("m2", "m2 · forearm mass, kg", 0.3, 4.0, 0.05),
    ("l4", "l4 · upper arm length, mm", 200.0, 420.0, 1.0),
    ("l5", "l5 · forearm length, mm", 150.0, 350.0, 1.0),
    ("a4_frac", "a4/l4 · arm centre of mass", 0.2, 0.8, 0.005),
    ("a5_frac", "a5/l5 · forearm centre of mass", 0.2, 0.8, 0.005),
)
# Workspace colourings: label -> (unit, what it means in plain words, values per point).
WORKSPACE_COLOURINGS = {
    "Arm weight carried by springs": (
        "%",
        "share of the gravity torque at the sprung joints R1, R4, R5 that the springs carry; "
        "100% = the springs hold the arm alone",
        lambda ev, cat: ws.spring_share(ev) * 100,
    ),
    "Motor effort still needed": (
        "N·mm",
        "torque the hardest-working motor (R2-R5) must still give after the springs",
        lambda ev, cat: ws.motor_torque_needed_nmm(ev),
    ),
    "Busiest motor": (
        "% of rating",
        "the highest motor use among R2-R5, as a share of its continuous rating",
        lambda ev, cat: motor_use(ev.balanced, cat).max(axis=1) * 100,
    ),
    "Shoulder motor R2 torque": (
        "N·mm",
        "|torque| of the R2 motor, the most loaded one",
        lambda ev, cat: np.abs(ev.balanced[:, 2]) * 1e3,
    ),
}


class PrototypeApp:
    """Builds the GUI and scene on ``server`` and keeps them in step with one state."""

    def __init__(self, server: viser.ViserServer, design: Design):
        self.server = server
        self.catalogue = load_catalogue()
        self.lock = threading.RLock()
        self.state = PrototypeState(design=design)
        self._syncing = False  # True while Python sets control values (ignore their callbacks)
        self.ready = False
        self.last_update_ms = 0.0
        server.gui.configure_theme(
            titlebar_content=None,
            control_width="large",
            show_share_button=False,
            brand_color=(25, 113, 194),
        )
        self._syncing_time = False  # True while playback moves the time slider
        self._paper_cache: tuple | None = None  # (design, Mov 1-3 evaluations)
        self.scene = Scene(server)
        self._build_gui()
        with self.lock:
            self.scene.load_robot(self.state.design, self.state.height_m)
            self._set_camera()
            self._refresh(scene=True)
            self.ready = True
            self._status()

    # ---- GUI ------------------------------------------------------------------------------
    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.add_markdown("**ExoProto** · Bilancia & Berselli (2021) exoskeleton, right arm")
        self.h_status = gui.add_html(readouts.status_html(False, 0))
        self.h_summary = gui.add_html("")
        self.h_torques = gui.add_html("")
        self.h_springs_out = gui.add_html("")
        tabs = gui.add_tab_group()
        with tabs.add_tab("Pose", icon=viser.Icon.HAND_MOVE):
            self._build_joints()
        with tabs.add_tab("Springs", icon=viser.Icon.SPIRAL):
            self._build_springs()
        with tabs.add_tab("Body", icon=viser.Icon.USER):
            self._build_body()
        with tabs.add_tab("Workspace", icon=viser.Icon.CHART_DOTS_3):
            self._build_workspace()
        with tabs.add_tab("Movements", icon=viser.Icon.PLAYER_PLAY):
            self.player = Player(self)
        with tabs.add_tab("Design tools", icon=viser.Icon.ADJUSTMENTS):
            self.tools = DesignTools(self)
        with tabs.add_tab("Files", icon=viser.Icon.FILE):
            self._build_files()

    def _build_joints(self) -> None:
        gui = self.server.gui
        d = self.state.design
        self.h_joints: list = []
        for i, j in enumerate(("R0", "R1", "R2", "R3", "R4", "R5")):
            h = gui.add_slider(
                f"Δθ{i} {JOINT_LABELS[j]}, °",
                min=d.dtheta_min_deg[i],
                max=d.dtheta_max_deg[i],
                step=0.5,
                initial_value=0.0,
                hint=f"Increment from the initial {d.theta0_deg[i]:g}° (Table 2), degrees",
            )
            h.on_update(self._joint_cb(i))
            self.h_joints.append(h)
        self.h_joint_err = gui.add_html(readouts.error_html(None, "joints-error"))
        reset = gui.add_button("Reset pose", icon=viser.Icon.REFRESH)
        reset.on_click(lambda _: self._apply(lambda s: s.reset_pose(), sync="all"))

    def _joint_cb(self, i: int):
        def cb(event) -> None:
            if self._syncing:
                return
            value = float(event.target.value)
            self._apply(lambda s: s.with_joint(i, value))

        return cb

    def _build_springs(self) -> None:
        gui = self.server.gui
        d = self.state.design
        self.h_spring_fields: dict[str, object] = {}
        self.h_zfl = gui.add_checkbox(
            "Zero-free-length springs (d0 = 0)",
            initial_value=False,
            hint="Ideal springs: balance R1 exactly (Eq. 4)",
        )
        self.h_zfl.on_update(self._zfl_cb)
        for joint, fields in SPRING_SLIDERS.items():
            with gui.add_folder(f"Spring at {joint}"):
                for key, label, lo, hi, step in fields:
                    h = gui.add_slider(
                        label, min=lo, max=hi, step=step, initial_value=float(getattr(d, key))
                    )
                    h.on_update(self._field_cb("springs", key))
                    self.h_spring_fields[key] = h
                n = joint[1]
                h = gui.add_number(
                    f"k{n} override, N/mm (0 = synthesised)",
                    initial_value=0.0,
                    min=0.0,
                    max=100.0,
                    step=0.001,
                )
                h.on_update(self._override_cb("k" + n))
                self.h_spring_fields["k" + n] = h
        self.h_spring_err = gui.add_html(readouts.error_html(None, "springs-error"))

    def _field_cb(self, section: str, key: str):
        def cb(event) -> None:
            if self._syncing:
                return
            value = float(event.target.value)
            self._apply(lambda s: s.with_design_values(section, **{key: value}))

        return cb

    def _override_cb(self, key: str):
        def cb(event) -> None:
            if self._syncing:
                return
            value = float(event.target.value)
            self._apply(lambda s: s.with_design_values("springs", **{key: value or None}))

        return cb

    def _zfl_cb(self, event) -> None:
        if self._syncing:
            return
        on = bool(event.target.value)
        self._apply(lambda s: s.with_zfl(on), sync="all")

    def _build_body(self) -> None:
        gui = self.server.gui
        d = self.state.design
        self.h_body_fields: dict[str, object] = {}
        with gui.add_folder("Body size"):
            labels = {p.label: p for p in PRESETS.values()}
            self.h_preset = gui.add_dropdown(
                "Preset",
                ("Custom", *labels),
                initial_value=PRESETS["male_p50"].label,
                hint="Body mass and height percentiles: " + PRESETS["male_p95"].source,
            )

            @self.h_preset.on_update
            def _(_event) -> None:
                if self._syncing or self.h_preset.value not in labels:
                    return
                p = labels[self.h_preset.value]
                self._apply(lambda s: s.with_body(p.body_mass_kg, p.height_m), sync="all")

            self.h_mass = gui.add_slider(
                "Body mass, kg",
                min=BODY_MASS_RANGE_KG[0],
                max=BODY_MASS_RANGE_KG[1],
                step=0.5,
                initial_value=self.state.body_mass_kg,
            )
            self.h_height = gui.add_slider(
                "Body height, m",
                min=HEIGHT_RANGE_M[0],
                max=HEIGHT_RANGE_M[1],
                step=0.01,
                initial_value=self.state.height_m,
            )
            self.h_mass.on_update(self._body_cb)
            self.h_height.on_update(self._body_cb)
            gui.add_markdown(
                "Scales m1, m2 with body mass and l4, l5 with height from the paper's "
                "80 kg, 1.80 m subject (Dempster's fractions)."
            )
        with gui.add_folder("Arm segments"):
            for key, label, lo, hi, step in BODY_SLIDERS:
                h = gui.add_slider(
                    label, min=lo, max=hi, step=step, initial_value=float(getattr(d, key))
                )
                h.on_update(self._field_cb("body", key))
                self.h_body_fields[key] = h
        self.h_body_err = gui.add_html(readouts.error_html(None, "body-error"))

    def _body_cb(self, _event) -> None:
        if self._syncing:
            return
        mass, height = float(self.h_mass.value), float(self.h_height.value)
        self._apply(lambda s: s.with_body(mass, height), sync="all")

    def _build_workspace(self) -> None:
        gui = self.server.gui
        self.h_ws_show = gui.add_checkbox("Show workspace (Fig. 9)", initial_value=False)
        self.h_ws_n = gui.add_dropdown(
            "Points", ("10000", "30000", "100000"), initial_value="10000"
        )
        self.h_ws_colour = gui.add_dropdown(
            "Colour by", tuple(WORKSPACE_COLOURINGS), initial_value="Arm weight carried by springs"
        )
        self.h_ws_hide = gui.add_checkbox(
            "Hide poses a wearer cannot take",
            initial_value=False,
            hint="Elbow flexion θ4 − θ5 outside 0–150° (Norkin & White); shown grey otherwise",
        )
        self.h_ws_legend = gui.add_html("")
        for h in (self.h_ws_show, self.h_ws_n, self.h_ws_colour, self.h_ws_hide):
            h.on_update(lambda _: self._locked(self._refresh_workspace))

    def _build_files(self) -> None:
        gui = self.server.gui
        b = gui.add_button("Download design (JSON)", icon=viser.Icon.DOWNLOAD)
        b.on_click(
            lambda e: self._send(e, "exoproto-design.json", self.state.design.to_json().encode())
        )
        up = gui.add_upload_button(
            "Upload design (JSON)", icon=viser.Icon.UPLOAD, mime_type="application/json"
        )
        up.on_upload(self._upload_design_cb)
        b = gui.add_button("Download movement torques (CSV)", icon=viser.Icon.DOWNLOAD)
        b.on_click(
            lambda e: self._send(
                e, f"exoproto-{self.player.name}-torques.csv", self.player.torques_csv().encode()
            )
        )
        b = gui.add_button("Download URDF folder (zip)", icon=viser.Icon.DOWNLOAD)
        b.on_click(lambda e: self._send(e, "exoproto-urdf.zip", self._urdf_zip()))
        self.h_files_msg = gui.add_html(readouts.error_html(None, "files-error"))

    # ---- state changes --------------------------------------------------------------------
    def _locked(self, fn) -> None:
        with self.lock:
            fn()

    def _apply(self, change, sync: str | None = None) -> None:
        """Apply ``change`` (state -> state) under the lock and redraw what depends on it."""
        t0 = time.perf_counter()
        with self.lock:
            old = self.state
            new = change(old)
            self.state = new
            design_changed = new.design != old.design
            if _geometry_key(new) != _geometry_key(old):  # meshes follow the lengths
                self.scene.load_robot(new.design, new.height_m)
            if sync is not None or design_changed:
                self._sync_controls(joints_only=sync == "joints" and not design_changed)
            self._refresh(scene=True)
            if design_changed:
                self.player.design_changed()
                self.tools.refresh_sizing()
                if self.h_ws_show.value:
                    self._refresh_workspace()
        self.last_update_ms = (time.perf_counter() - t0) * 1e3

    def paper_evaluations(self) -> dict:
        """Mov 1-3 evaluated for the current design; computed once per design, shared by the
        movement maxima and the motor sizing."""
        design = self.state.design
        if self._paper_cache is None or self._paper_cache[0] != design:
            self._paper_cache = (design, evaluate_movements(design))
        return self._paper_cache[1]

    def _sync_controls(self, joints_only: bool = False) -> None:
        """Set controls to the state (without re-entering the callbacks)."""
        s, d = self.state, self.state.design
        self._syncing = True
        try:
            for i, h in enumerate(self.h_joints):
                if not joints_only:
                    h.min, h.max = d.dtheta_min_deg[i], d.dtheta_max_deg[i]
                if h.value != s.dtheta_deg[i]:
                    h.value = float(s.dtheta_deg[i])
            if joints_only:
                return
            for key, h in self.h_spring_fields.items():
                v = getattr(d, key)
                h.value = 0.0 if v is None else float(v)
            for key in ("d01", "d04", "d05"):
                self.h_spring_fields[key].disabled = s.zfl
            self.h_zfl.value = s.zfl
            for key, h in self.h_body_fields.items():
                h.value = float(getattr(d, key))
            self.h_mass.value = s.body_mass_kg
            self.h_height.value = s.height_m
            self.h_preset.value = next(
                (
                    p.label
                    for p in PRESETS.values()
                    if (p.body_mass_kg, p.height_m) == (s.body_mass_kg, s.height_m)
                ),
                "Custom",
            )
        finally:
            self._syncing = False

    def _refresh(self, scene: bool) -> None:
        """Readouts (and the scene) for the current state."""
        s = self.state
        ev = s.evaluation()
        with self.server.atomic():
            if scene:
                self.scene.set_pose(s.design, ev)
            self.h_summary.content = readouts.summary_line(ev)
            self.h_torques.content = readouts.torque_table(ev, self.catalogue)
            self.h_springs_out.content = readouts.spring_table(ev)
            self.h_joint_err.content = readouts.error_html(s.messages.get("joints"), "joints-error")
            self.h_spring_err.content = readouts.error_html(
                s.messages.get("springs"), "springs-error"
            )
            self.h_body_err.content = readouts.error_html(s.messages.get("body"), "body-error")
            self._status()

    def _status(self, note: str = "") -> None:
        self.h_status.content = readouts.status_html(self.ready, self.state.revision, note)

    def _refresh_workspace(self) -> None:
        if not self.h_ws_show.value:
            self.scene.show_workspace(None, None)
            self.h_ws_legend.content = ""
            return
        design = self.state.design
        n = int(self.h_ws_n.value)
        sample = ws.sample(design, n)
        ev = sample.evaluation
        name = self.h_ws_colour.value
        unit, meaning, fn = WORKSPACE_COLOURINGS[name]
        values = fn(ev, self.catalogue)
        ok = ws.wearable(design, sample.dtheta_rad)
        lo, hi = float(np.min(values[ok])) if ok.any() else 0.0, float(np.max(values))
        colors = ramp_colors(values, lo, hi)
        colors[~ok] = (150, 150, 150)
        pts = sample.Q
        if self.h_ws_hide.value:
            pts, colors = pts[ok], colors[ok]
        self.scene.show_workspace(pts, colors)
        self.h_ws_legend.content = (
            f'<div data-testid="ws-legend" style="font-size:0.8em">'
            f"<b>{name}</b> ({unit}): {html.escape(meaning)}. Each dot is one reachable "
            f"wrist position (end effector Q), {len(pts)} dots."
            f'<div style="height:10px;background:{RAMP_CSS};border-radius:3px"></div>'
            f'<div style="display:flex;justify-content:space-between"><span>{lo:.0f} {unit}'
            f"</span><span>{hi:.0f} {unit}</span></div>"
            + (
                ""
                if self.h_ws_hide.value
                else f"<span style='color:#969696'>■</span> grey: {int((~ok).sum())} poses a "
                "wearer cannot take (elbow outside 0–150°)"
            )
            + "</div>"
        )

    # ---- files ----------------------------------------------------------------------------
    def _send(self, event, filename: str, content: bytes) -> None:
        if event.client is not None:
            event.client.send_file_download(filename, content, save_immediately=True)

    def _upload_design_cb(self, event) -> None:
        f = event.target.value
        try:
            text = f.content.decode("utf-8")
            design = Design.from_json(text)
        except UnicodeDecodeError:
            self._files_message(f"{f.name}: not a UTF-8 text file; nothing was changed.")
            return
        except DesignError as exc:
            self._files_message(f"{f.name}: {exc}. Nothing was changed.")
            return
        self._apply(lambda s: s.with_design(design), sync="all")
        self._files_message(None, ok=f"Loaded design {f.name}.")

    def _files_message(self, error: str | None, ok: str = "") -> None:
        if error:
            self.h_files_msg.content = readouts.error_html(error, "files-error")
        else:
            self.h_files_msg.content = (
                f'<div data-testid="files-error" style="font-size:0.8em">{ok}</div>'
            )

    def upload_trajectory(self, name: str, content: bytes) -> str | None:
        """Parse a trajectory upload; returns an error text, or None when it was loaded."""
        try:
            mov = parse_trajectory_csv(content.decode("utf-8"), self.state.design, name=name)
        except UnicodeDecodeError:
            return f"{name}: not a UTF-8 text file"
        except TrajectoryError as exc:
            return f"{name}: {exc}"
        self.player.add_movement(mov)
        return None

    def _urdf_zip(self) -> bytes:
        import tempfile

        from ..urdf import write_urdf_folder

        with self.lock:
            design, height = self.state.design, self.state.height_m
        with tempfile.TemporaryDirectory() as tmp:
            root = Path(tmp) / "exoproto_urdf"
            write_urdf_folder(design, root, height_m=height)
            buf = io.BytesIO()
            with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
                for p in sorted(root.rglob("*")):
                    if p.is_file():
                        zf.write(p, p.relative_to(root.parent))
        return buf.getvalue()

    # ---- camera ---------------------------------------------------------------------------
    def _set_camera(self) -> None:
        """A fixed default view of the mannequin's right side and the device."""
        ev = evaluate(self.state.design, np.zeros(6))
        S = self.scene.T_world_base[:3, :3] @ ev.kinematics.S[0] + self.scene.T_world_base[:3, 3]
        target = np.array([S[0] + 0.15, S[1], S[2] - 0.35])
        self.server.initial_camera.look_at = target
        self.server.initial_camera.position = target + np.array([1.55, -2.0, 0.55])
        self.server.initial_camera.fov = np.radians(45.0)


def _geometry_key(s: PrototypeState) -> tuple:
    d = s.design
    return (d.l1, d.r1, d.r2, d.r3, d.l4, d.l5, s.height_m)


def serve(
    design: Design, host: str = "127.0.0.1", port: int = 8080, block: bool = True
) -> tuple[viser.ViserServer, PrototypeApp]:
    """Start the prototype; prints the URL. With ``block``, runs until Ctrl-C."""
    t0 = time.perf_counter()
    server = viser.ViserServer(host=host, port=port, label="ExoProto", verbose=False)
    app = PrototypeApp(server, design)
    shown = "127.0.0.1" if host in ("0.0.0.0", "127.0.0.1", "localhost") else host
    print(
        f"ExoProto ready in {time.perf_counter() - t0:.1f} s: http://{shown}:{server.get_port()}",
        flush=True,
    )
    if not block:
        return server, app
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        app.player.stop()
        server.stop()
        app.scene.close()
    return server, app
