"""The playback's text overlay: time, support phase and each side's gait-cycle %, and the legend of the arrows.

meshcat draws the 3-D scene only; the overlay is a small HTML panel (plain DOM and JavaScript, no network) put
into the self-contained HTML of :meth:`~robowalk_pin.viewer.player.GaitPlayer.write_html`. Its script reads the
animation clock of meshcat's viewer (``viewer.animator.time``: seconds since the first frame, wrapping when
the animation loops) on every browser frame and shows, for the data frame at that time (the last frame at or
before it):

* ``t`` — the trial's own time [s] (``time[0] + clock``);
* the support phase (right/left single support, double support, flight; :class:`~robowalk_pin.motion.phases.Phase`);
* per side, *stance* or *swing* and the % of that side's own gait cycle: ``100 (t − t_IC) / (t_IC' − t_IC)``
  between its initial contacts (contact onsets) around ``t``; "—" before the first and after the last one;
* the device's support of each leg (ON/OFF) when the player shows the device.

The legend names every arrow kind the player draws with its colour and the scale (1 body weight =
:data:`~robowalk_pin.viewer.player.ARROW_METRES_PER_BW` m) and the body colours (right red, left blue).
"""

from __future__ import annotations

import html as _html
import json

import numpy as np

__all__ = ["PHASE_LABELS", "cycle_percent", "inject_overlay", "overlay_html"]

#: Text of each :class:`~robowalk_pin.motion.phases.Phase` value (FLIGHT, SSP_RIGHT, SSP_LEFT, DSP).
PHASE_LABELS = ("flight", "right single support", "left single support", "double support")


def cycle_percent(time: np.ndarray, contact: np.ndarray) -> np.ndarray:
    """(N,) % of one foot's own gait cycle at each frame; NaN outside its first and last initial contacts.

    ``100 (t − t_a) / (t_b − t_a)`` with ``t_a ≤ t < t_b`` consecutive initial contacts (frames where
    ``contact`` becomes True), as :mod:`robowalk_pin.motion.strides` normalises a stride.
    """
    t = np.asarray(time, dtype=float)
    c = np.asarray(contact, dtype=bool)
    onsets = np.flatnonzero(np.diff(c.astype(np.int8)) == 1) + 1
    out = np.full(t.size, np.nan)
    for a, b in zip(onsets[:-1], onsets[1:], strict=True):
        out[a:b] = 100.0 * (t[a:b] - t[a]) / (t[b] - t[a])
    return out


def _rgb(color: tuple[float, float, float]) -> str:
    return "#" + "".join(f"{round(255 * x):02x}" for x in color)


def overlay_html(time: np.ndarray, phase: np.ndarray | None, contact: np.ndarray | None,
                 legend: list[tuple[str, tuple[float, float, float]]], scale_text: str,
                 support: np.ndarray | None = None) -> str:
    """The overlay (module docstring): a ``<div>`` and its ``<script>``, to insert before ``</body>``.

    Args:
        time: (N,) the frames' times [s].
        phase: (N,) :class:`~robowalk_pin.motion.phases.Phase` values, or None (no phase line).
        contact: (N, 2) right/left contact state, or None (no cycle line).
        legend: (text, colour 0–1) of each arrow kind and body colour shown.
        scale_text: the arrows' scale, e.g. ``"1 body weight = 0.5 m"``.
        support: (N, 2) bool, the device's support ON per leg, or None.
    """
    t = np.asarray(time, dtype=float)
    data = {"t": np.round(t - t[0], 6).tolist(), "t0": float(t[0])}
    if phase is not None:
        data["phase"] = np.asarray(phase, dtype=int).tolist()
        data["labels"] = list(PHASE_LABELS)
    if contact is not None:
        c = np.asarray(contact, dtype=bool)
        data["contact"] = [c[:, 0].astype(int).tolist(), c[:, 1].astype(int).tolist()]
        data["cycle"] = [[None if not np.isfinite(x) else int(round(float(x))) for x in cycle_percent(t, c[:, k])]
                         for k in range(2)]  # whole percent, rounded here (the page prints it as it is)
    if support is not None:
        s = np.asarray(support, dtype=bool)
        data["support"] = [s[:, 0].astype(int).tolist(), s[:, 1].astype(int).tolist()]
    rows = "".join(f'<div><span style="display:inline-block;width:14px;height:4px;margin:0 6px 3px 0;'
                   f'background:{_rgb(color)}"></span>{_html.escape(text)}</div>' for text, color in legend)
    return f"""
<div id="robowalk-overlay" style="position:fixed;left:10px;top:10px;z-index:10;padding:8px 10px;
 font:13px/1.35 system-ui,sans-serif;color:#222;background:rgba(255,255,255,0.82);border-radius:6px;
 pointer-events:none;white-space:nowrap">
 <div id="robowalk-clock" style="font-weight:600">t = {t[0]:.2f} s</div>
 <div id="robowalk-phase"></div><div id="robowalk-cycle"></div><div id="robowalk-support"></div>
 <div style="margin-top:6px">{rows}<div style="color:#555">arrows: {_html.escape(scale_text)}</div></div>
</div>
<script>
(function () {{
  var D = {json.dumps(data, separators=(",", ":"))};
  function el(id) {{ return document.getElementById(id); }}
  function frameAt(s) {{
    var lo = 0, hi = D.t.length - 1;
    if (s <= D.t[0]) return 0;
    while (lo < hi) {{ var mid = (lo + hi + 1) >> 1; if (D.t[mid] <= s + 1e-9) lo = mid; else hi = mid - 1; }}
    return lo;
  }}
  function side(k, i) {{
    var name = k ? "left" : "right", c = D.cycle[k][i];
    return name + " " + (D.contact[k][i] ? "stance" : "swing") + " " + (c === null ? "\\u2014" : c + " %");
  }}
  function tick() {{
    var a = window.viewer && window.viewer.animator, s = a ? a.time : 0;
    var i = frameAt(s);
    window.robowalkFrame = i;
    el("robowalk-clock").textContent = "t = " + (D.t0 + D.t[i]).toFixed(2) + " s";
    if (D.phase) el("robowalk-phase").textContent = D.labels[D.phase[i]];
    if (D.cycle) el("robowalk-cycle").textContent = side(0, i) + " \\u00b7 " + side(1, i) + " of the gait cycle";
    if (D.support) el("robowalk-support").textContent = "device support: right " + (D.support[0][i] ? "ON" : "OFF")
      + ", left " + (D.support[1][i] ? "ON" : "OFF");
    window.requestAnimationFrame(tick);
  }}
  window.requestAnimationFrame(tick);
}})();
</script>
"""


def inject_overlay(page: str, overlay: str) -> str:
    """``page`` (an HTML document) with ``overlay`` inserted before its last ``</body>`` (appended if none)."""
    at = page.rfind("</body>")
    return page + overlay if at < 0 else page[:at] + overlay + page[at:]
