"""effects.yaml: the effects a gap diagnosis named, with their fitted forms and parameters, as typed frozen
dataclasses that ``peel simulate``, ``peel sweep`` and sim_robot take (schema in docs/gap.md).

Unknown keys, unknown effect names or forms and out-of-range parameters are refused naming the key. The ranges
are the physical ones of the families (docs/gap.md), not the fit grids.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from peel_ros.config import ConfigError
from peel_ros.core.gap import effects as E
from peel_ros.core.gap import sensing as SN
from peel_ros.core.gap import servo as SV

SCHEMA = "peel_ros/effects/1"
ACT_EFFECTS = ("actuator_lag", "command_latency")
OBJ_EFFECTS = ("adhesion", "air_drag", "viscous_friction", "plate_compliance")
SENS_EFFECTS = ("camera_latency",)
# object parameter keys and their physical ranges (tile weight M/52 g = 2.6 mN for the cheese: adhesion up to
# ~20 tile weights; a drag or viscous coefficient of 1 N s/m per tile would stop a tile in ~10 ms)
# per form: (adhesion range: a meniscus of a wet/fatty film, 0.05-5 mm; Stribeck velocity 0.1-100 mm/s)
FORM_PARAMS = {"adhesion": {"adhesion_mn_per_tile": (0.0, 50.0)},
               "adhesion_range": {"adhesion_mn_per_tile": (0.0, 50.0), "range_mm": (0.05, 5.0)},
               "adhesion_load": {"adhesion_mn_per_tile": (0.0, 50.0), "range_mm": (0.0, 5.0)},
               "air_drag": {"drag_n_s_per_m_per_tile": (0.0, 1.0)},
               "film": {"film_n_s_per_m_per_tile": (0.0, 5.0), "range_mm": (0.01, 5.0)},
               "viscous": {"viscous_n_s_per_m_per_tile": (0.0, 1.0)},
               "stribeck": {"stribeck_velocity_mm_s": (0.1, 100.0)},
               "compliance": {"f_n_hz": (2.0, 500.0), "damping_ratio": (0.01, 2.0)},
               "compliance_damped": {"f_n_hz": (2.0, 500.0), "damping_ratio": (0.01, 2.0)},
               "bending": {"f_n_hz": (2.0, 500.0), "damping_ratio": (0.01, 2.0)},
               # the bar's lateral sway: the plate's mass 0-200 mm above the bar's axis
               "sway": {"lever_mm": (0.0, 200.0), "f_n_hz": (2.0, 500.0), "damping_ratio": (0.01, 2.0)},
               "sway_high": {"lever_mm": (0.0, 200.0), "f_n_hz": (2.0, 500.0), "damping_ratio": (0.01, 2.0)}}
EFFECT_FORMS = E.FORMS
OBJ_FORMS = {e: f[0] for e, f in EFFECT_FORMS.items()}
DELAY_MS_MAX = {"actuation": 200.0, "sensing": 500.0}
CAMERA_EARLY_MS_MAX = -30.0   # a stamp may be early by up to half an exposure + half a rolling readout
# the camera forms' keys (peel_ros.core.gap.sensing.FORMS): a tracker's gains hold at the frame rate it was fitted at
SENS_FORM_KEYS = {"delay": ("delay_ms",), "delay+jitter": ("delay_ms", "jitter_ms"),
                  "tracker": ("tracking_index", "frame_rate_hz"),
                  "tracker+delay": ("delay_ms", "tracking_index", "frame_rate_hz"),
                  "predictor": ("horizon_ms", "frame_rate_hz"),
                  "predictor+delay": ("delay_ms", "horizon_ms", "frame_rate_hz"),
                  "transform": ("transform_lead_ms",), "interpolated": ("transform_rate_hz",),
                  "scale": ("image_scale",), "roll": ("roll_leak_mm_per_deg",),
                  "marker": ("marker_offset_mm", "marker_angle_deg")}
FRAME_RATE_HZ_RANGE = (1.0, 1000.0)


def _num(where: str, v, lo: float, hi: float) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise ConfigError(f"{where}: expected a number, got {v!r}")
    if not lo <= float(v) <= hi:
        raise ConfigError(f"{where}: {v} is outside the physical range [{lo:g}, {hi:g}]")
    return float(v)


def _keys(where: str, d, allowed) -> dict:
    if not isinstance(d, dict):
        raise ConfigError(f"{where}: expected a mapping, got {type(d).__name__}")
    for k in d:
        if k not in allowed:
            raise ConfigError(f"{where}.{k}: unknown key (allowed: {', '.join(allowed)})")
    return d


@dataclass(frozen=True)
class JointServo:
    """One joint's servo: first order (tau_ms), lead-lag (tau_ms, t_z_ms), second order (f_n_hz,
    damping_ratio), rate limit (tau_ms, v_max_rad_s) or feed-forward (f_n_hz, damping_ratio, ff_miss)."""

    tau_ms: float | None = None
    f_n_hz: float | None = None
    damping_ratio: float | None = None
    t_z_ms: float | None = None
    v_max_rad_s: float | None = None
    ff_miss: float | None = None



@dataclass(frozen=True)
class ActuationEffect:
    effect: str
    form: str
    delay_ms: float
    joints: tuple   # 4 x (JointServo | None); None = that joint is not modelled (passes the command through)

    def servo_model(self) -> SV.ServoModel:
        names = SV.joint_params(self.form)
        js = []
        for j in self.joints:
            if j is None or not names:
                js.append(None)
            else:
                js.append(tuple(getattr(j, SV.param_key(n)) / SV.DISPLAY[n][2] for n in names))
        return SV.ServoModel(self.form, self.delay_ms * 1e-3, tuple(js))


@dataclass(frozen=True)
class ObjectEffect:
    effect: str
    form: str
    parameters: tuple  # ((key, value), ...)

    def get(self, key: str) -> float:
        return dict(self.parameters)[key]


@dataclass(frozen=True)
class SensingEffect:
    effect: str
    form: str
    delay_ms: float
    jitter_ms: float = 0.0   # SD of the frame times (form delay+jitter)
    tracking_index: float | None = None   # the tracker forms: Kalata's Lambda, and the frame rate it holds at
    frame_rate_hz: float | None = None
    horizon_ms: float | None = None   # the predictor forms: how far ahead each pose is carried
    transform_lead_ms: float | None = None   # the transform form: the plate's transform newer than the exposure
    transform_rate_hz: float | None = None   # the interpolated form: the rate of the plate transform's samples
    image_scale: float | None = None   # the scale form: the pose's positions against the truth's (about the plate)
    roll_leak_mm_per_deg: float | None = None   # the roll form: the pose's shift across the bar with the plate's roll
    marker_offset_mm: float | None = None   # the marker form: the tracked point's distance from the object's centre
    marker_angle_deg: float | None = None   # ... and its direction on the object (from the measured yaw's x axis)

    def plate_frame(self) -> bool:
        """A form that leaks the plate's own motion into the pose (a vision pipeline's plate transform)."""
        return self.transform_lead_ms is not None or self.transform_rate_hz is not None

    def tracker_gains(self) -> tuple[float, float] | None:
        """(alpha, beta) per frame of the tracker forms, else None."""
        return None if self.tracking_index is None else SN.tracker_gains(self.tracking_index)


@dataclass(frozen=True)
class EffectsFile:
    actuation: ActuationEffect | None = None
    object_dynamics: ObjectEffect | None = None
    sensing: SensingEffect | None = None

    def names(self) -> list[str]:
        return [e.effect for e in (self.actuation, self.object_dynamics, self.sensing) if e is not None]

    def actuation_filter(self, dt_s: float, q0):
        """The servo as a joint-command filter for sim_robot (None without an actuation effect): call
        ``.step(q_cmd)`` once per control period and drive the simulated joints with the result."""
        if self.actuation is None:
            return None
        return SV.ActuationFilter(self.actuation.servo_model(), dt_s, q0)

    def sheet_effects(self):
        """The kernel's SheetEffects of the object-stage effect (the paper's model otherwise)."""
        from peel_ros.core.physics.params import SheetEffects

        o = self.object_dynamics
        if o is None or o.effect == "plate_compliance":
            return SheetEffects()
        if o.form == "adhesion":
            return SheetEffects(adhesion_n=o.get("adhesion_mn_per_tile") * 1e-3)
        if o.form == "adhesion_range":
            return SheetEffects(adhesion_n=o.get("adhesion_mn_per_tile") * 1e-3, adhesion_range_m=o.get("range_mm") * 1e-3)
        if o.form == "adhesion_load":
            return SheetEffects(adhesion_n=o.get("adhesion_mn_per_tile") * 1e-3,
                                adhesion_range_m=o.get("range_mm") * 1e-3, adhesion_load=True)
        if o.form == "air_drag":
            return SheetEffects(drag_lin_n_s_per_m=o.get("drag_n_s_per_m_per_tile"))
        if o.form == "film":
            return SheetEffects(film_n_s_per_m=o.get("film_n_s_per_m_per_tile"), film_range_m=o.get("range_mm") * 1e-3)
        if o.form == "stribeck":
            return SheetEffects(stribeck_velocity_m_s=o.get("stribeck_velocity_mm_s") * 1e-3)
        return SheetEffects(viscous_n_s_per_m=o.get("viscous_n_s_per_m_per_tile"))

    def plate_motion(self, motion, arm):
        """(PlateMotion, x_phase_deg): the steady plate motion the object sees when ``motion`` is commanded: through
        the fitted servo (A_p, B_p, X phase), then the plate's compliance (a torsion mode on Theta, the bending mode
        on X; invisible to the encoders)."""
        A, Bmm, xph = motion.amplitude_deg, motion.linear_amplitude_mm, 0.0
        if self.actuation is not None:
            A, Bmm, xph = SV.plate_through_servo(arm, self.actuation.servo_model(), A, Bmm, motion.omega_p_rad_s)
        o = self.object_dynamics
        if o is not None and o.effect == "plate_compliance" and o.form not in E.SWAY_FORMS:
            # the library's resonance (u = (f_ref / f_n)^2 puts its natural frequency at f_n)
            Hc = E.compliance_H(motion.omega_p_rad_s, (E.COMPLIANCE_REF_HZ / o.get("f_n_hz")) ** 2,
                                o.get("damping_ratio"))
            if o.form == "bending":   # a bending mode moves X, not Theta
                Bmm *= abs(Hc)
                xph += math.degrees(math.atan2(Hc.imag, Hc.real))
            else:
                A *= abs(Hc)
                xph -= math.degrees(math.atan2(Hc.imag, Hc.real))
        return replace(motion, amplitude_deg=A, linear_amplitude_mm=Bmm), xph

    def for_simulation(self, motion, arm):
        """(PlateMotion, SheetEffects) for core.physics.simulation.simulate: the object's truth (the sensing effect only
        changes what a camera would see, not the object)."""
        m, xph = self.plate_motion(motion, arm)
        p = E.Plate(m.amplitude_deg, m.linear_amplitude_mm, xph)
        o = self.object_dynamics
        if o is not None and o.form in E.SWAY_FORMS:   # the bar's lateral sway moves the plate along Y
            p = E.sway_plate(p, m.omega_p_rad_s, o.get("lever_mm"), o.get("f_n_hz"), o.get("damping_ratio"))
        return m, p.sheet_effects(self.sheet_effects())


def parse_effects(data, where: str = "effects") -> EffectsFile:
    d = _keys(where, data, ("schema", "actuation", "object_dynamics", "sensing"))
    if d.get("schema", SCHEMA) != SCHEMA:
        raise ConfigError(f"{where}.schema: {d.get('schema')!r}, expected {SCHEMA!r}")
    act = obj = sens = None
    if d.get("actuation") is not None:
        w = f"{where}.actuation"
        a = _keys(w, d["actuation"], ("effect", "form", "delay_ms", "joints"))
        if a.get("effect") not in ACT_EFFECTS:
            raise ConfigError(f"{w}.effect: unknown actuation effect {a.get('effect')!r} "
                              f"(choose {', '.join(ACT_EFFECTS)})")
        if a.get("form") not in SV.FORMS:
            raise ConfigError(f"{w}.form: unknown form {a.get('form')!r} (choose {', '.join(SV.FORMS)})")
        form = a["form"]
        delay = _num(f"{w}.delay_ms", a.get("delay_ms", 0.0), 0.0, DELAY_MS_MAX["actuation"])
        if SV.has_delay(form) and "delay_ms" not in a:
            raise ConfigError(f"{w}.delay_ms: required by the form {form!r}")
        if not SV.has_delay(form) and delay != 0.0:
            raise ConfigError(f"{w}.delay_ms: the form {form!r} has no delay (got {delay} ms)")
        joints = []
        names = SV.joint_params(form)
        jl = a.get("joints", [None] * 4 if not names else None)
        if not isinstance(jl, list) or len(jl) != 4:
            raise ConfigError(f"{w}.joints: expected a list of 4 entries (joint1..joint4; null = not modelled)")
        for k, j in enumerate(jl):
            wj = f"{w}.joints[{k}]"
            if j is None or not names:
                if j is not None:
                    raise ConfigError(f"{wj}: the form 'delay' has no joint servo parameters")
                joints.append(None)
                continue
            keys = [SV.param_key(n) for n in names]
            _keys(wj, j, keys)
            vals = {}
            for n, key in zip(names, keys):
                if key not in j:
                    raise ConfigError(f"{wj}.{key}: required by the form {form!r}")
                lo, hi = (SV.DISPLAY[n][2] * r for r in SV.RANGES[n])
                vals[key] = _num(f"{wj}.{key}", j[key], lo, hi)
            joints.append(JointServo(**vals))
        act = ActuationEffect(a["effect"], form, delay, tuple(joints))
    if d.get("object_dynamics") is not None:
        w = f"{where}.object_dynamics"
        a = _keys(w, d["object_dynamics"], ("effect", "form", "parameters"))
        e = a.get("effect")
        if e not in OBJ_EFFECTS:
            raise ConfigError(f"{w}.effect: unknown object-dynamics effect {e!r} (choose {', '.join(OBJ_EFFECTS)})")
        form = a.get("form", OBJ_FORMS[e])
        if form not in EFFECT_FORMS[e]:
            raise ConfigError(f"{w}.form: {form!r}; the effect {e} has the forms {', '.join(EFFECT_FORMS[e])}")
        p = _keys(f"{w}.parameters", a.get("parameters", {}), tuple(FORM_PARAMS[form]))
        vals = []
        for key, (lo, hi) in FORM_PARAMS[form].items():
            if key not in p:
                raise ConfigError(f"{w}.parameters.{key}: required by the form {form} of {e}")
            vals.append((key, _num(f"{w}.parameters.{key}", p[key], lo, hi)))
        obj = ObjectEffect(e, form, tuple(vals))
    if d.get("sensing") is not None:
        w = f"{where}.sensing"
        a = _keys(w, d["sensing"], ("effect", "form", "parameters"))
        if a.get("effect") not in SENS_EFFECTS:
            raise ConfigError(f"{w}.effect: unknown sensing effect {a.get('effect')!r} (choose camera_latency)")
        form = a.get("form", "delay")
        if form not in SENS_FORM_KEYS:
            raise ConfigError(f"{w}.form: {form!r}; camera_latency has the forms "
                              + ", ".join(repr(f) for f in SENS_FORM_KEYS))
        keys = SENS_FORM_KEYS[form]
        p = _keys(f"{w}.parameters", a.get("parameters", {}), keys)
        for key in keys:
            if key not in p:
                raise ConfigError(f"{w}.parameters.{key}: required by camera_latency ({form})")
        num = lambda key, lo, hi: _num(f"{w}.parameters.{key}", p[key], lo, hi) if key in p else None
        # negative: stamped early against the mean capture time (start of exposure or of a rolling readout)
        sens = SensingEffect("camera_latency", form, num("delay_ms", CAMERA_EARLY_MS_MAX, DELAY_MS_MAX["sensing"]) or 0.0,
                             num("jitter_ms", 0.0, 20.0) or 0.0, num("tracking_index", *SN.TRACKING_INDEX_RANGE),
                             num("frame_rate_hz", *FRAME_RATE_HZ_RANGE),
                             num("horizon_ms", *(1e3 * v for v in SN.HORIZON_RANGE_S)),
                             num("transform_lead_ms", *(1e3 * v for v in SN.TRANSFORM_RANGE_S)),
                             num("transform_rate_hz", *SN.TF_RATE_RANGE_HZ), num("image_scale", *SN.SCALE_RANGE),
                             num("roll_leak_mm_per_deg", *(v * SN.ROLL_MM_PER_DEG for v in SN.ROLL_LEAK_RANGE_M)),
                             num("marker_offset_mm", *(1e3 * v for v in SN.MARKER_OFFSET_RANGE_M)),
                             num("marker_angle_deg", -180.0, 180.0))
    return EffectsFile(act, obj, sens)


def load_effects(path: str | Path) -> EffectsFile:
    import yaml

    p = Path(path)
    try:
        data = yaml.safe_load(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{p}: no such effects file") from None
    except yaml.YAMLError as e:
        raise ConfigError(f"{p}: not valid YAML ({e})") from None
    return parse_effects(data if data is not None else {}, where=str(p))


def effects_to_dict(ef: EffectsFile) -> dict:
    out: dict = {"schema": SCHEMA, "actuation": None, "object_dynamics": None, "sensing": None}
    if ef.actuation is not None:
        a = ef.actuation
        js = []
        for j in a.joints:
            if j is None:
                js.append(None)
            else:
                js.append({k: _round(getattr(j, k)) for k in map(SV.param_key, SV.joint_params(a.form))})
        out["actuation"] = {"effect": a.effect, "form": a.form, "delay_ms": _round(a.delay_ms), "joints": js}
    if ef.object_dynamics is not None:
        o = ef.object_dynamics
        out["object_dynamics"] = {"effect": o.effect, "form": o.form,
                                  "parameters": {k: _round(v) for k, v in o.parameters}}
    if ef.sensing is not None:
        sp = {k: _round(getattr(ef.sensing, k)) for k in SENS_FORM_KEYS[ef.sensing.form]}
        out["sensing"] = {"effect": "camera_latency", "form": ef.sensing.form, "parameters": sp}
    return out


def _round(v: float) -> float:
    """4 significant digits (far below the fits' uncertainty)."""
    return float(f"{v:.4g}")


def dump_effects(ef: EffectsFile, path: str | Path) -> None:
    import yaml

    text = ("# effects named by `peel gap diagnose` (docs/gap.md); take it with peel simulate/sweep --effects FILE\n"
            + yaml.safe_dump(effects_to_dict(ef), sort_keys=False))
    Path(path).write_text(text, encoding="utf-8")


def effects_from_report(rep: dict, fits: dict) -> EffectsFile:
    """The EffectsFile of a diagnosis: each stage's named effect with its form and parameters fitted on all runs.

    fits: {"actuation": ServoModel | None, "object_dynamics": raw value | None, "sensing": delay_s | None}."""
    st = rep["verdict"]["stages"]
    act = obj = sens = None
    a = st["actuation"]
    if a["effect"] not in ("none", "unexplained") and fits.get("actuation") is not None:
        m = fits["actuation"]
        names = SV.joint_params(m.form)
        js = []
        for p in m.joints:
            if p is None or not names:
                js.append(None)
            else:
                js.append(JointServo(**{SV.param_key(n): v * SV.DISPLAY[n][2] for n, v in zip(names, p)}))
        act = ActuationEffect(a["effect"], m.form, m.delay_s * 1e3 if SV.has_delay(m.form) else 0.0, tuple(js))
    od = st["object_dynamics"]
    if od["effect"] not in ("none", "unexplained") and fits.get("object_dynamics") is not None:
        u, cfg, form = fits["object_dynamics"]
        e = od["effect"]
        form = form or OBJ_FORMS[e]
        if form == "adhesion":
            params = (("adhesion_mn_per_tile", u * 1e3),)
        elif form == "adhesion_range":
            params = (("adhesion_mn_per_tile", u * 1e3), ("range_mm", cfg.adhesion_range_mm))
        elif form == "adhesion_load":
            params = (("adhesion_mn_per_tile", u * 1e3), ("range_mm", cfg.adhesion_load_range_mm))
        elif form == "air_drag":
            params = (("drag_n_s_per_m_per_tile", u),)
        elif form == "film":
            params = (("film_n_s_per_m_per_tile", u), ("range_mm", cfg.film_range_mm))
        elif form == "viscous":
            params = (("viscous_n_s_per_m_per_tile", u),)
        elif form == "stribeck":
            params = (("stribeck_velocity_mm_s", u * 1e3),)
        elif form in E.SWAY_FORMS:
            params = (("lever_mm", E.sway_lever_mm(cfg, form)), ("f_n_hz", E.COMPLIANCE_REF_HZ / math.sqrt(u)),
                      ("damping_ratio", cfg.compliance_damping_ratio))
        else:
            params = (("f_n_hz", E.COMPLIANCE_REF_HZ / math.sqrt(u)), ("damping_ratio", E.form_damping(cfg, form)))
        obj = ObjectEffect(e, form, params)
    s = st["sensing"]
    if s["effect"] == "camera_latency" and fits.get("sensing") is not None:
        f = fits["sensing"]   # a sensing.CameraFit
        lam, hz = f.tracking_index, getattr(f, "horizon_s", None)
        tr = getattr(f, "transform_s", None)
        sens = SensingEffect("camera_latency", f.form, float(f) * 1e3, f.sigma * 1e3, lam,
                             None if lam is None and hz is None else 1.0 / f.frame_s,
                             None if hz is None else hz * 1e3, None if tr is None else tr * 1e3,
                             getattr(f, "tf_rate_hz", None), getattr(f, "scale", None),
                             None if getattr(f, "roll_m", None) is None else f.roll_m * SN.ROLL_MM_PER_DEG,
                             None if getattr(f, "marker_m", None) is None else f.marker_m * 1e3,
                             None if getattr(f, "marker_m", None) is None
                             else (math.degrees(f.marker_angle_rad) + 180.0) % 360.0 - 180.0)
    ef = EffectsFile(act, obj, sens)
    return parse_effects(effects_to_dict(ef), where="effects (from the diagnosis)")  # the same checks as a file
