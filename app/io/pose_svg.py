"""A picture of one pose as inline SVG, drawn from the model's kinematics: the device's links, the
wearer's arm, the shoulder S, the elbow, the end effector Q and the springs' lines, seen from the
wearer's right side (x forward to the right, z up) and from the front (y, the wearer's left, to
the right, z up), both at one scale. No browser, WebGL or font file is needed: the report prints
it from the CLI on any machine.

Every drawn point carries its model coordinates in mm (``data-x-mm``, ``data-y-mm``,
``data-z-mm``) beside its pixel coordinates, and each view says its map (``data-scale-px-per-mm``,
``data-origin-px``: px = origin + scale * (h, -z)), so a test can check both against the
kinematics.
"""

from __future__ import annotations

import html
from dataclasses import dataclass

import numpy as np

from app.core.units import MM_PER_M
from app.design.design import SPRING_JOINTS, Design
from app.design.kinematics import forward, theta_rad
from app.model.springs import endpoints

__all__ = ["PosePoints", "pose_points", "pose_svg"]

WIDTH_PX, VIEW_H_PX, PAD_PX, GAP_PX = 680.0, 122.0, 16.0, 10.0
MIN_VIEW_W_PX = 215.0  # the front view's least width, room for its title
DEVICE = "#495057"
ARM = "#e8a87c"
SPRING = "#d6336c"
S_COLOUR, ELBOW_COLOUR, Q_COLOUR = "#1c7ed6", "#2f9e44", "#f59f00"


@dataclass(frozen=True)
class PosePoints:
    """One pose's points in the base frame (CS0), mm, each (3,) or (k, 3).

    chain: (6, 3) the frames' origins after A0..A5 (A0's is the R0/R1 base; A5's is Q), the
    device's links joined in order. S, elbow, Q: the kinematics' points. hand: the wearer's hand
    on the arm line, elbow + (Q - chain[4]) (the forearm link's vector from the elbow).
    springs: {joint: (2, 3) anchor, attachment}.
    """

    chain: np.ndarray
    S: np.ndarray
    elbow: np.ndarray
    Q: np.ndarray
    hand: np.ndarray
    springs: dict[str, np.ndarray]


def pose_points(design: Design, dtheta_deg: np.ndarray) -> PosePoints:
    """The points of the pose ``dtheta_deg`` (6,) increments in degrees, mm."""
    th = theta_rad(design, np.radians(np.asarray(dtheta_deg, dtype=float))[None, :])
    k = forward(design, th)
    ends = endpoints(design, k.T_base_frame, th)[0] * MM_PER_M
    chain = k.T_base_frame[0, :, :3, 3] * MM_PER_M
    elbow = k.elbow[0] * MM_PER_M
    q = k.Q[0] * MM_PER_M
    return PosePoints(
        chain=chain,
        S=k.S[0] * MM_PER_M,
        elbow=elbow,
        Q=q,
        hand=elbow + (q - chain[4]),
        springs={j: ends[i] for i, j in enumerate(SPRING_JOINTS)},
    )


def _all(p: PosePoints) -> np.ndarray:
    return np.vstack([p.chain, p.S, p.elbow, p.Q, p.hand, *p.springs.values()])


def _view(p: PosePoints, axis: int, title: str, scale: float, left_px: float, w_px: float,
          labels: bool) -> str:  # fmt: skip
    """One view ``w_px`` wide from ``left_px``: horizontal model axis ``axis`` (0: x, 1: y)
    against z; ``labels``: the points' names beside them."""
    pts = _all(p)
    h_mid = (pts[:, axis].min() + pts[:, axis].max()) / 2
    z_mid = (pts[:, 2].min() + pts[:, 2].max()) / 2
    ox = left_px + w_px / 2 - scale * h_mid
    oy = VIEW_H_PX / 2 + 18 + scale * z_mid

    def xy(v: np.ndarray) -> tuple[float, float]:
        return ox + scale * float(v[axis]), oy - scale * float(v[2])

    def data(v: np.ndarray) -> str:
        return f'data-x-mm="{v[0]:.1f}" data-y-mm="{v[1]:.1f}" data-z-mm="{v[2]:.1f}"'

    def line(a: np.ndarray, b: np.ndarray, colour: str, width: float, extra: str = "") -> str:
        (x1, y1), (x2, y2) = xy(a), xy(b)
        return (f'<line x1="{x1:.1f}" y1="{y1:.1f}" x2="{x2:.1f}" y2="{y2:.1f}" '
                f'stroke="{colour}" stroke-width="{width}" stroke-linecap="round" '
                f"{extra}/>")  # fmt: skip

    def dot(v: np.ndarray, name: str, r: float, fill: str, label: str = "", dy: float = -7,
            end: bool = False) -> str:  # fmt: skip
        x, y = xy(v)
        at = f'x="{x - 5:.1f}" text-anchor="end"' if end else f'x="{x + 5:.1f}"'
        text = (f'<text {at} y="{y + dy:.1f}" font-size="11">{html.escape(label)}</text>'
                if label and labels else "")  # fmt: skip
        return (f'<circle data-point="{name}" {data(v)} cx="{x:.1f}" cy="{y:.1f}" r="{r}" '
                f'fill="{fill}" stroke="#000" stroke-width="0.6"/>{text}')  # fmt: skip

    out = [
        f'<g data-view="{title}" data-axis="{"xy"[axis]}" data-scale-px-per-mm="{scale:.6f}" '
        f'data-origin-px="{ox:.3f} {oy:.3f}">',
        f'<rect x="{left_px:.1f}" y="0" width="{w_px:.0f}" height="{VIEW_H_PX + 36:.0f}" '
        'fill="#fbfbfb" stroke="#ced4da"/>',
        f'<text x="{left_px + 8:.1f}" y="16" font-size="12" font-weight="600">'
        f"{html.escape(title)}</text>",
    ]
    # the wearer's arm under the device: upper arm S -> elbow, forearm elbow -> hand
    out.append(line(p.S, p.elbow, ARM, 9, 'opacity="0.8"'))
    out.append(line(p.elbow, p.hand, ARM, 7, 'opacity="0.8"'))
    for i in range(len(p.chain) - 1):
        out.append(line(p.chain[i], p.chain[i + 1], DEVICE, 3.5, f'data-link="{i + 1}"'))
    for j, (a, b) in p.springs.items():
        out.append(line(a, b, SPRING, 2, f'data-spring="{j}" stroke-dasharray="5 3"'))
        out.append(dot(a, f"{j}-anchor", 2, SPRING))
        out.append(dot(b, f"{j}-attachment", 2, SPRING))
    for i, v in enumerate(p.chain):
        out.append(dot(v, f"frame{i}", 2.5, "#adb5bd"))
    out.append(dot(p.S, "S", 4.5, S_COLOUR, "shoulder S"))
    out.append(dot(p.elbow, "elbow", 4, ELBOW_COLOUR, "elbow", 16))
    out.append(dot(p.Q, "Q", 4, Q_COLOUR, "hand Q", 16, end=True))
    out.append("</g>")
    return "".join(out)


def pose_svg(design: Design, dtheta_deg: np.ndarray) -> str:
    """The pose ``dtheta_deg`` (6,) deg as one inline ``<svg>``: side view and front view."""
    p = pose_points(design, dtheta_deg)
    pts = _all(p)
    span_x, span_y, span_z = (max(float(np.ptp(pts[:, a])), 1.0) for a in (0, 1, 2))
    room_w = WIDTH_PX - GAP_PX - 4 * PAD_PX
    scale = min(room_w / (span_x + span_y), (VIEW_H_PX - 2 * PAD_PX) / span_z)
    w_front = max(MIN_VIEW_W_PX, scale * span_y + 2 * PAD_PX)
    w_side = WIDTH_PX - GAP_PX - w_front
    if scale * span_x + 2 * PAD_PX > w_side:  # the front view's least width took the room
        scale = (w_side - 2 * PAD_PX) / span_x
    legend_y = VIEW_H_PX + 52

    def key(x: float, colour: str, words: str) -> str:
        return (f'<circle cx="{x + 5}" cy="-4" r="4" fill="{colour}" stroke="#000" '
                f'stroke-width="0.6"/><text x="{x + 13}" y="0">{words}</text>')  # fmt: skip

    legend = (
        f'<g font-size="11" transform="translate(2 {legend_y})">'
        f'<line x1="0" y1="-4" x2="20" y2="-4" stroke="{DEVICE}" stroke-width="3.5"/>'
        '<text x="25" y="0">exoskeleton</text>'
        f'<line x1="100" y1="-4" x2="120" y2="-4" stroke="{ARM}" stroke-width="8"/>'
        '<text x="125" y="0">wearer\'s arm</text>'
        f'<line x1="210" y1="-4" x2="230" y2="-4" stroke="{SPRING}" stroke-width="2" '
        'stroke-dasharray="5 3"/><text x="235" y="0">springs</text>'
        + key(295, S_COLOUR, "shoulder S")
        + key(380, ELBOW_COLOUR, "elbow")
        + key(440, Q_COLOUR, "hand Q")
        + f'<text x="{WIDTH_PX - 2:.0f}" y="0" text-anchor="end">100 mm = {100 * scale:.0f} px'
        "</text></g>"
    )
    width = WIDTH_PX
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" role="img" data-testid="pose-svg" '
        f'viewBox="0 0 {width:.0f} {legend_y + 6:.0f}" width="100%" '
        'aria-label="the pose from the right side and from the front" '
        'font-family="Helvetica, Arial, sans-serif">'
        + _view(
            p, 0, "From the wearer's right side (forward to the right)", scale, 0.0, w_side, True
        )
        + _view(p, 1, "From the front, facing the wearer", scale, w_side + GAP_PX, w_front, False)
        + legend
        + "</svg>"
    )
