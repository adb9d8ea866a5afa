"""The report files of one comparison: CSVs, figures and ``summary.json`` (written last)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

__all__ = ["STRIDE_COLUMNS", "TABLES", "event_stride_sources", "report_tables", "stance_percents", "stance_rows",
           "stance_summary", "stride_quantities", "stride_rows", "stride_sources", "stride_text", "write_report"]

STRIDE_COLUMNS = ("side", "quantity", "unit", "percent", "strides", "without_mean", "without_sd", "with_mean",
                  "with_sd")


def stride_sources(result, events=None) -> dict[str, list]:
    """Each side's strides (:class:`~robowalk_pin.motion.strides.Stride`): from ``events`` if given, else from
    the contact state of the solve without the device (:func:`~robowalk_pin.motion.strides.contact_strides`).

    Args:
        result: the :class:`~robowalk_pin.dynamics.comparison.ComparisonResult`.
        events: :class:`~robowalk_pin.motion.phases.GaitEvents` (e.g. of an ``--events`` file): strides from
            heel strike to heel strike, stance to the toe off between
            (:func:`~robowalk_pin.motion.strides.event_strides`); a side without two heel strikes has no
            strides. Strides outside the trial's time are left out.
    """  # noqa: D205
    from ..motion.strides import contact_strides

    t = result.time
    if events is None:
        return {side: contact_strides(t, result.without.contact[:, k]) for k, side in enumerate("rl")}
    return event_stride_sources(events, float(t[0]), float(t[-1]))


def event_stride_sources(events, t0: float, t1: float) -> dict[str, list]:
    """Each side's strides of ``events`` (:func:`~robowalk_pin.motion.strides.event_strides`) that lie in the
    trial's time ``t0 ≤ start < end ≤ t1`` [s] (:func:`stride_sources`; a streamed trial knows them before its
    frames).
    """  # noqa: D205
    from ..motion.strides import event_strides

    out = {}
    for side in "rl":
        strides = event_strides(events.heel_strike.get(side, ()), events.toe_off.get(side, ()))
        out[side] = [s for s in strides if t0 <= s.start and s.end <= t1]
    return out


def stride_rows(result, per_kg: bool = False, events=None, forces=None) -> tuple[list[tuple], dict[str, int]]:
    """The rows of ``strides.csv``: each side's curves over its own strides, 0–100 %, mean and SD.

    Per side (r, l), normalised to that foot's initial contacts (:func:`stride_sources`: the contact state's,
    or those of ``events``): the hip, knee and ankle moments [N·m; N·m/kg with ``per_kg``], the foot's
    vertical ground reaction (the floor reaction with the device) and felt load [N; % of body weight], the
    knee joint force |F| [N; % BW], without and with the device, and ``in_stance`` [fraction]: 1 before the
    stride's foot off, 0 after, its mean the fraction of strides in stance at each percentage (the same
    without and with; over the strides whose foot off is known). ``forces``: ``result.joint_forces()`` when
    already computed.

    Returns:
        ``(rows, strides per side)``; each row follows ``STRIDE_COLUMNS``.
    """
    import numpy as np

    from ..motion.strides import resample_between, stride_mean_sd

    rows, counts = [], {}
    pct = np.arange(101)
    quantities = stride_quantities(result, forces, per_kg)
    for side, strides in stride_sources(result, events).items():
        counts[side] = len(strides)
        if not strides:
            continue
        bounds = [(s.start, s.end) for s in strides]
        for name, (unit, a, b) in quantities[side].items():
            ma, sa = stride_mean_sd(resample_between(result.time, a, bounds))
            mb, sb = stride_mean_sd(resample_between(result.time, b, bounds))
            rows += [(side, name, unit, int(p), len(strides), ma[p], sa[p], mb[p], sb[p]) for p in pct]
        rows += stance_rows(side, strides)
    return rows, counts


def stance_percents(strides) -> np.ndarray:
    """(S',) the stance share ``100 (t_off − t_start) / (t_end − t_start)`` [%] of the strides with a known foot off.

    ``strides``: :class:`~robowalk_pin.motion.strides.Stride` items, or an (S, 3) array of their (start, foot off,
    end) [s].
    """
    import numpy as np

    a = np.asarray(strides, dtype=float).reshape(-1, 3)
    a = a[np.isfinite(a[:, 1])]
    return 100.0 * (a[:, 1] - a[:, 0]) / (a[:, 2] - a[:, 0])


def stance_rows(side: str, strides) -> list[tuple]:
    """The ``in_stance`` rows of ``strides.csv`` of one side's strides (:func:`stance_percents`' ``strides``).

    Per cycle percentage c the mean and SD over the strides with a known foot off of ``1[c < stance %]``
    (:func:`~robowalk_pin.motion.strides.stance_curves`, in bounded memory:
    :func:`~robowalk_pin.motion.strides.stance_mean_sd`; the same without and with the device); none without one.
    """
    from ..motion.strides import stance_mean_sd

    stance = stance_percents(strides)
    if not stance.size:
        return []
    m, sd = stance_mean_sd(stance)
    return [(side, "in_stance", "fraction", p, stance.size, m[p], sd[p], m[p], sd[p]) for p in range(len(m))]


def stride_quantities(result, forces=None, per_kg: bool = False) -> dict[str, dict[str, tuple]]:
    """The curves of ``strides.csv`` per side: ``{side: {quantity: (unit, without (N,), with (N,))}}``, scaled.

    Moments ``τ`` [N·m] or ``τ / m`` [N·m/kg], forces ``F`` [N] or ``100 F / W`` [% BW] with ``per_kg`` (m the
    human's mass, W its weight). ``forces``: ``result.joint_forces()`` when already computed. A streamed trial
    folds the same curves stride by stride (:mod:`robowalk_pin.report.stream_report`).
    """
    wo, wi = result.without, result.with_device
    mass, weight = result.human_mass, result.body_weight
    moment = (1.0 / mass, "N·m/kg") if per_kg else (1.0, "N·m")
    force = (100.0 / weight, "% BW") if per_kg else (1.0, "N")
    forces = result.joint_forces() if forces is None else forces
    out = {}
    for k, side in enumerate("rl"):
        curves = {}
        for joint in ("hip", "knee", "ankle"):
            j = wo.joint_names.index(f"{joint}_{side}")
            curves[f"{joint}_moment"] = (moment, wo.tau[:, j], wi.tau[:, j])
        curves["vertical_ground_reaction"] = (force, wo.wrenches[:, k, 1], wi.wrenches[:, k, 1])
        curves["vertical_felt_load"] = (force, wo.wrenches[:, k, 1], result.felt_load[:, k, 1])
        if forces is not None:
            c = forces["without"].column(f"knee_{side}")
            curves["knee_joint_force"] = (force, forces["without"].magnitude[:, c], forces["with"].magnitude[:, c])
        out[side] = {name: (unit, a * scale, b * scale) for name, ((scale, unit), a, b) in curves.items()}
    return out


def stride_text(rows: list[tuple]) -> str:
    """The text of ``strides.csv``: the header :data:`STRIDE_COLUMNS` and the rows of :func:`stride_rows`."""
    lines = [",".join(STRIDE_COLUMNS)] + [",".join(str(v) if isinstance(v, str | int) else repr(float(v)) for v in r)
                                          for r in rows]
    return "\n".join(lines) + "\n"


#: The per-frame tables of a report, in the order they are written.
TABLES = ("joint_torques.csv", "device.csv", "ground_reactions.csv", "felt_load.csv", "joint_forces.csv")


def report_tables(result, forces=None) -> list[tuple]:
    """The per-frame tables of the report: (file name, column labels, (N, k) values) in :data:`TABLES` order.

    ``forces``: ``result.joint_forces()`` when already computed (joint_forces.csv is left out when None and the
    result has no model). A streamed trial writes the same tables chunk by chunk
    (:mod:`robowalk_pin.report.stream_report`).
    """
    import numpy as np

    wo, wi, seat = result.without, result.with_device, result.seat
    names = wo.joint_names[3:]
    cols = ([f"tau_{n}_without" for n in names] + [f"tau_{n}_with" for n in names]
            + ["felt_z_r_without", "felt_z_l_without", "felt_z_r_with", "felt_z_l_with", "grf_z_r_with",
               "grf_z_l_with", "phase"])
    data = np.column_stack([wo.tau[:, 3:], wi.tau[:, 3:], wo.wrenches[:, :, 1], result.felt_load[:, :, 1],
                            wi.wrenches[:, :, 1], wo.phase.astype(float)])
    out = [(TABLES[0], cols, data)]
    dcols = [f"{q}_{s}" for s in "rl" for q in ("F1", "F2", "seat_fx", "seat_fz", "target_fz", "motor_torque",
                                                 "motor_speed_rpm", "motor_power", "knee_torque")]
    ddata = np.column_stack([np.column_stack([seat.roller_forces[:, k], seat.seat_force[:, k], seat.target[:, k],
                                              seat.motor_torque[:, k], seat.motor_speed_rpm[:, k],
                                              seat.motor_power[:, k], seat.knee_torque[:, k]]) for k in range(2)])
    out.append((TABLES[1], dcols, ddata))
    gcols = [f"{q}_{s}_{case}" for case in ("without", "with") for s in "rl"
             for q in ("fx", "fz", "my_sole", "cop_x", "felt_fx", "felt_fz")]
    gdata = []
    for res, felt in ((wo, wo.wrenches[:, :, :2]), (wi, result.felt_load)):
        for k in range(2):
            gdata += [res.wrenches[:, k, 0], res.wrenches[:, k, 1], res.wrenches[:, k, 2], res.cop[:, k],
                      felt[:, k, 0], felt[:, k, 1]]
    out.append((TABLES[2], gcols, np.column_stack(gdata)))
    dec = result.felt_load_decomposition()
    parts = ("reduction", "support", "swing_leg_weight", "swing_leg_inertia")
    fdata = np.full((wo.time.size, 1 + len(parts)), np.nan)
    fdata[dec["frame"], 0] = dec["stance"]
    for c, key in enumerate(parts, start=1):
        fdata[dec["frame"], c] = dec[key]
    out.append((TABLES[3], ["stance_side", *(f"{k}_N" for k in parts)], fdata))
    forces = result.joint_forces() if forces is None else forces
    if forces is not None:
        jcols, jdata = [], []
        for case, f in forces.items():
            for c, name in enumerate(f.names):
                jcols += [f"{name}_{q}_{case}" for q in ("fx", "fz", "axial", "magnitude")]
                jdata += [f.world[:, c, 0], f.world[:, c, 1], f.axial[:, c], f.magnitude[:, c]]
        out.append((TABLES[4], jcols, np.column_stack(jdata)))
    return out


def stance_summary(strides: dict) -> dict[str, dict | None]:
    """Per side the stance share of the strides with a known foot off: ``{"mean", "sd" [%], "strides"}``.

    ``100 (t_off − t_start) / (t_end − t_start)`` per stride (:func:`stance_percents`; each side's strides as
    it takes them), its mean and sample SD (0 for one stride; None for none).
    """
    out = {}
    for side, items in strides.items():
        pct = stance_percents(items)
        out[side] = {"mean": float(pct.mean()) if pct.size else None,
                     "sd": (float(pct.std(ddof=1)) if pct.size > 1 else 0.0) if pct.size else None,
                     "strides": int(pct.size)}
    return out


def write_report(out: Path, summary: dict, result, human=None, figures: bool = False, pdf: bool = False,
                 per_kg: bool = False, spec=None) -> list[Path]:
    """The report, each file written atomically, ``summary.json`` last (its presence marks a complete report).

    Files: joint_torques.csv (without/with), device.csv (rollers, motor), ground_reactions.csv (foot
    wrenches, CoP, felt load), felt_load.csv (the single-support felt-load reduction of the stance foot
    and its parts, NaN off single support: ``reduction = support + swing_leg_weight + swing_leg_inertia``),
    joint_forces.csv (hip/knee/ankle reaction forces, world x/z, along the segment and |F|, without/with;
    :mod:`robowalk_pin.dynamics.joint_forces`), strides.csv (each side's curves over its own strides, 0–100 %,
    mean ± SD without/with: :func:`stride_rows`; per kg and % BW with ``per_kg``; the strides of the events in
    ``summary["events"]`` when it is there, an ``--events`` file's), the figures of
    :mod:`robowalk_pin.report.figures` if ``figures`` (on the strides of strides.csv, per kg with ``per_kg``,
    the motor figure over the envelope of ``spec``, a :class:`~robowalk_pin.device.motor.MotorSpec`, if given),
    summary.json (with ``strides``: strides per side, their source and each side's stance share).
    """
    from ..io.atomic import atomic_write_text
    from ..io.csv_table import write_csv

    out.mkdir(parents=True, exist_ok=True)
    files, forces = [], result.joint_forces()
    for name, cols, data in report_tables(result, forces):
        files.append(out / name)
        write_csv(files[-1], cols, result.time, data)
    files.append(out / "summary.json")
    events = None
    if isinstance(summary.get("events"), dict):  # an --events file (pipeline.trial): its events in the trial
        from ..motion.events import events_from_dict

        events = events_from_dict(summary["events"])
    rows, counts = stride_rows(result, per_kg, events, forces)
    summary["strides"] = {**counts, "per_kg": per_kg, "source": "contact state" if events is None else
                          f"events ({summary['events']['file']})",
                          "stance_percent": stance_summary(stride_sources(result, events))}
    files.insert(-1, out / "strides.csv")
    atomic_write_text(files[-2], stride_text(rows))
    if figures:
        from .figures import write_report_figures

        sources = None if events is None else stride_sources(result, events)  # the strides of strides.csv
        files[-1:-1] = write_report_figures(result, human, out, pdf=pdf, spec=spec, per_kg=per_kg, sources=sources)
    atomic_write_text(files[-1], json.dumps(summary, indent=2, allow_nan=False) + "\n")  # written last: complete
    return files
