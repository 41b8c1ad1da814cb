"""The Wearer tab (app/ui/panels/wearer.py): the wearer's angles against the normal range of
motion, the moments the wearer's muscles supply with and without the device and the relief, the
shoulder misalignment, the two cuffs' force and pressure against the published thresholds, and
the "follow the shoulder" note. Pure functions of ``app.wearer.wearer_report``'s document (one
pose): nothing is computed here but unit choices and words."""

from __future__ import annotations

import html

from app.ui.readouts.common import LEVEL_COLOURS, STYLE

# a cuff's pressure level (app.wearer.cuffs.pressure_level) -> (colour, words)
PRESSURE_LEVELS = {
    "below discomfort": (LEVEL_COLOURS["ok"], "comfortable"),
    "discomfort": (LEVEL_COLOURS["high"], "uncomfortable"),
    "pain": (LEVEL_COLOURS["over"], "painful"),
}


def _rgb(colour: str) -> tuple[int, int, int]:
    """'#rrggbb' -> (r, g, b), 0..255."""
    r, g, b = (int(colour[i : i + 2], 16) for i in (1, 3, 5))
    return r, g, b


PRESSURE_RGB = {k: _rgb(c) for k, (c, _w) in PRESSURE_LEVELS.items()}  # the cuffs in the scene
CUFF_WORDS = {"upper_arm": "Upper-arm cuff", "forearm": "Forearm cuff"}
OK_MARK = '<span style="color:#2f9e44">✓</span>'
OUT_MARK = '<b style="color:#e03131">⚠ outside</b>'


def _plane_words(plane_deg: float) -> str:
    """The direction the upper arm is raised in, plane of elevation in deg (ISB)."""
    if plane_deg >= 135 or plane_deg <= -135:
        return "across the body"
    if plane_deg >= 60:
        return "forward"
    if plane_deg >= 30:
        return "forward and to the side"
    if plane_deg >= -30:
        return "to the side"
    return "backward"


def relief_words(relief_pct: float | None, part: str, who: str = "The springs") -> str:
    """ "The springs take 67% of the effort off the shoulder" (a negative relief: they add)."""
    if relief_pct is None:
        return f"No effort is needed at the {part} here."
    if relief_pct < 0:
        return f"{who} add {-relief_pct:.0f}% to the effort at the {part}."
    return f"{who} take {relief_pct:.0f}% of the effort off the {part}."


def wearer_html(doc: dict, elevation_limit_deg: float, row: int = 0) -> str:
    """The tab's readout at pose ``row`` of ``doc`` (app.wearer.wearer_report);
    ``elevation_limit_deg``: the table's limit of humeral elevation in this pose's plane."""
    rom = doc["rom"]
    lo, hi = rom["elbow_flexion_deg"]
    flex = doc["elbow_flexion_deg"][row]
    elev = doc["humeral_elevation_deg"][row]
    plane = doc["plane_of_elevation_deg"][row]
    flex_ok = lo <= flex <= hi
    elev_ok = elev <= elevation_limit_deg
    inside = doc["within_rom"][row]
    out = [STYLE, '<div data-testid="wearer">']
    verdict = (
        '<span style="color:#2f9e44">within the normal range of motion</span>'
        if inside
        else '<b style="color:#e03131">⚠ outside the normal range of motion</b>'
    )
    out.append(
        f'<div style="font-size:0.85em;margin:2px 0" data-testid="wearer-rom" '
        f'data-inside="{int(inside)}"><b>The wearer\'s arm</b>: {verdict} '
        f'<span style="opacity:0.7">({html.escape(rom["name"])} table)</span></div>'
    )
    out.append('<table class="exo-t">')
    out.append(
        f'<tr><td class="l">Elbow bent</td><td data-testid="wearer-elbow-deg">{flex:.0f}°</td>'
        f'<td class="l" data-testid="wearer-elbow-range">(normal {lo:g}-{hi:g}°) '
        f"{OK_MARK if flex_ok else OUT_MARK}</td></tr>"
    )
    out.append(
        f'<tr><td class="l">Upper arm raised {_plane_words(plane)}</td>'
        f'<td data-testid="wearer-elevation-deg">{elev:.0f}°</td>'
        f'<td class="l" data-testid="wearer-elevation-range">(normal 0-'
        f"{elevation_limit_deg:.0f}° this way) {OK_MARK if elev_ok else OUT_MARK}</td></tr>"
    )
    out.append("</table>")

    # the moments the wearer supplies
    sh, el = doc["shoulder_moment_nmm"], doc["elbow_moment_nmm"]
    out.append(
        '<div style="font-size:0.85em;margin:6px 0 2px 0"><b>Effort the wearer\'s muscles '
        "make</b> to hold the arm here (N·mm)</div>"
    )
    out.append(
        '<table class="exo-t"><tr><th class="l"></th><th>Alone</th><th>Springs only</th>'
        "<th>Motors on</th></tr>"
    )
    for part, m in (("shoulder", sh), ("elbow", el)):
        out.append(
            f'<tr><td class="l">{part.capitalize()}</td>'
            + "".join(
                f'<td data-testid="wearer-{part}-{k}">{m[k][row]:.0f} N·mm</td>'
                for k in ("unassisted", "springs_only", "device")
            )
            + "</tr>"
        )
    out.append("</table>")
    for part in ("shoulder", "elbow"):
        pct = doc["relief"][f"{part}_springs_only"]["mean_pct"]  # one pose: its relief
        shown = "" if pct is None else f"{pct:.0f}"
        out.append(
            f'<div style="font-size:0.85em;margin:1px 0" data-testid="wearer-relief-{part}" '
            f'data-pct="{shown}">{html.escape(relief_words(pct, part))}</div>'
        )
    out.append(
        '<p class="exo-note">Alone: without the device. Springs only: the device worn with its '
        "motors off. Motors on: each motor gives the torque the model computes to hold the "
        "arm. The device rests where the cuffs balance it, so part of that help does not "
        "reach the arm. The effort is the moment about the shoulder's centre and the elbow's "
        "bending moment.</p>"
    )

    # the shoulder misalignment
    mis = doc["misalignment_mm"][row]
    fitted = "the paper's initial pose" if doc["shoulder_fitted"] == "initial" else "rest"
    out.append(
        '<div style="font-size:0.85em;margin:6px 0 2px 0"><b>Shoulder</b>: the device\'s '
        f'shoulder joint is <b data-testid="wearer-misalignment-mm">{mis:.1f} mm</b> from the '
        f"wearer's shoulder centre (strapped on at {fitted}; the wearer's shoulder rises as "
        "the arm is raised).</div>"
    )

    # the cuffs
    cuffs = doc["cuffs"]
    support = "motors on" if cuffs["support"] == "device" else "springs only"
    out.append(
        '<div style="font-size:0.85em;margin:6px 0 2px 0"><b>Cuffs</b> on the skin '
        f"({support})</div>"
    )
    out.append(
        '<table class="exo-t"><tr><th class="l">Cuff</th><th>Force</th><th>Pressure</th>'
        '<th class="l">Feels</th></tr>'
    )
    for cuff, words in CUFF_WORDS.items():
        c = cuffs[cuff]
        level = c["level"][row]
        colour, feel = PRESSURE_LEVELS[level]
        out.append(
            f'<tr><td class="l">{words} <span style="opacity:0.7">({c["width_mm"]:g} mm wide, '
            f"{c['area_mm2']:.0f} mm²)</span></td>"
            f'<td data-testid="wearer-{cuff}-force">{c["force_n"][row]:.1f} N</td>'
            f'<td data-testid="wearer-{cuff}-pressure">{c["pressure_kpa"][row]:.1f} kPa</td>'
            f'<td class="l" data-testid="wearer-{cuff}-level" data-level="{html.escape(level)}" '
            f'style="color:{colour};font-weight:600">{feel}</td></tr>'
        )
    out.append("</table>")
    th = {t["name"]: t for t in cuffs["thresholds_kpa"]}
    d, p = th["discomfort"], th["pain"]
    out.append(
        f'<p class="exo-note" data-testid="wearer-thresholds">Discomfort from '
        f"{d['range'][0]:g} kPa (range {d['range'][0]:g}-{d['range'][1]:g}), pain from "
        f"{p['range'][0]:g} kPa (range {p['range'][0]:g}-{p['range'][1]:g}): measured at the "
        f"{html.escape(d['site'])} ({html.escape(d['source'])}); no values for the arm are "
        "published. In the scene each cuff is coloured: "
        + " ".join(f'<span style="color:{c}">●</span> {w}' for c, w in PRESSURE_LEVELS.values())
        + ".</p>"
    )
    out.append("</div>")
    return "".join(out)


def follow_html(on: bool, ran_out: list[str], misalignment_mm: float | None) -> str:
    """The note under the "follow the shoulder" box: what it did and where R0/R1 ran out."""
    if not on:
        body = (
            "Off: the device settles on the arm, R0 and R1 included (no motor). Tick to set "
            "R0 and R1 from the wearer's shoulder instead and read the device and arm as one "
            "rigid body (the arm keeps its direction)."
        )
    elif not ran_out:
        body = (
            "R0 and R1 follow the wearer's shoulder; the misalignment left is "
            f"{misalignment_mm:.1f} mm."
        )
    else:
        body = (
            "R0 and R1 follow the wearer's shoulder as far as they can: "
            + "; ".join(html.escape(r) for r in ran_out)
            + f". The misalignment left is {misalignment_mm:.1f} mm."
        )
    return (
        f'<div class="exo-note" data-testid="wearer-follow" data-on="{int(on)}" '
        f'style="font-size:0.75em">{body}</div>'
    )
