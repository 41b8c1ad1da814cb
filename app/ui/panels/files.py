"""Files tab: download and upload the design, download the URDF folder and the one-page report."""

from __future__ import annotations

import io
import tempfile
import zipfile
from pathlib import Path

import viser

from app.core.errors import DesignError
from app.design.design import Design
from app.export.urdf import write_urdf_folder
from app.ui.readouts.common import error_html
from app.ui.state import AppContext, Update

REPORT_LABEL = "Download report (HTML)"  # tagged data-testid="report" (app/ui/panels/share.py)


def send(event: viser.GuiEvent, filename: str, content: bytes) -> None:
    """Send a file to the browser that clicked (nothing for an event without a client)."""
    if event.client is not None:
        event.client.send_file_download(filename, content, save_immediately=True)


class FilesPanel:
    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        gui = ctx.gui
        b = gui.add_button("Download design (JSON)", icon=viser.Icon.DOWNLOAD)
        b.on_click(lambda e: send(e, "exoproto-design.json", self._design_json()))
        up = gui.add_upload_button(
            "Upload design (JSON)", icon=viser.Icon.UPLOAD, mime_type="application/json"
        )
        up.on_upload(self._upload_cb)
        b = gui.add_button("Download URDF folder (zip)", icon=viser.Icon.DOWNLOAD)
        b.on_click(lambda e: send(e, "exoproto-urdf.zip", self.urdf_zip()))
        b = gui.add_button(REPORT_LABEL, icon=viser.Icon.DOWNLOAD)  # data-testid "report"
        b.on_click(lambda e: send(e, "exoproto-report.html", self.report_html()))
        self.h_msg = gui.add_html(error_html(None, "files-error"))

    def _design_json(self) -> bytes:
        with self.ctx.lock:
            return self.ctx.state.design.to_json().encode()

    def _upload_cb(self, event: viser.GuiEvent) -> None:
        f = event.target.value
        try:
            # part numbers from the spring catalogue in use (a vendor's, if one was loaded)
            catalogue = self.ctx.state.design.catalogue
            design = Design.from_json(f.content.decode("utf-8"), catalogue=catalogue)
        except UnicodeDecodeError:
            self._message(f"{f.name}: not a UTF-8 text file; nothing was changed.")
            return
        except DesignError as exc:
            self._message(f"{f.name}: {exc}. Nothing was changed.")
            return
        self.ctx.apply(lambda s: s.with_design(design), sync="all")
        self._message(None, ok=f"Loaded design {f.name}.")

    def _message(self, error: str | None, ok: str = "") -> None:
        self.h_msg.content = error_html(error, "files-error", ok=ok)

    def urdf_zip(self) -> bytes:
        with self.ctx.lock:
            design, height = self.ctx.state.design, self.ctx.state.height_m
        with tempfile.TemporaryDirectory() as tmp:
            root = Path(tmp) / "exoproto_urdf"
            write_urdf_folder(design, root, height_m=height)
            buf = io.BytesIO()
            with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
                for p in sorted(root.rglob("*")):
                    if p.is_file():
                        zf.write(p, p.relative_to(root.parent))
        return buf.getvalue()

    def report_html(self) -> bytes:
        """The one-page report of ``report --html`` at the pose shown (app.io.report_html)."""
        from app.io.report import report
        from app.io.report_html import report_html

        with self.ctx.lock:
            design, pose = self.ctx.state.design, self.ctx.state.dtheta_deg
        return report_html(report(design), design, pose, name="the design in the browser").encode()

    def update(self, u: Update) -> None:
        pass

    def close(self) -> None:
        pass
