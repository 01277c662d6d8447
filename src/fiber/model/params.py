"""The model's parameter set: every constant, with units in its name, validated on creation.

Internal units of the simulator are um (length), s (time) and nN (force); 1 kPa is exactly
1 nN/um^2, so stresses convert by area alone. :class:`Params` holds values in the units their
names state; :meth:`Params.derived` converts once, at this boundary, to the internal units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from fiber.errors import ParameterError
from fiber.model.parameter_sets import meyer2010

_D = {**meyer2010.TABLE1, **meyer2010.OPEN_CHOICES}

# Hard physical limits (model reference P-4), refused before any work: beyond them a value
# describes no muscle, where the plausible ranges (P-1, P-2) only warn. No structure is thinner
# than an atom (0.1 nm) or longer than a muscle (1 m); no solid is stiffer than diamond
# (Young's modulus 1.2 TPa) or bears a stress above its modulus.
_ATOM_UM, _MUSCLE_UM, _DIAMOND_MPA = 1e-4, 1e6, 1.2e6
_SIZE = (_ATOM_UM, _MUSCLE_UM, "no structure is thinner than an atom (0.1 nm) or longer than a muscle (1 m)")
_LENGTH = (0.0, _MUSCLE_UM, "no length of a fiber exceeds a muscle's (1 m)")
_STIFF = (0.0, _DIAMOND_MPA, "no solid is stiffer than diamond (1.2 TPa)")
_STRESS = (0.0, _DIAMOND_MPA * 1e3, "no solid bears a stress above diamond's modulus (1.2 TPa)")
HARD_LIMITS: dict[str, tuple[float, float, str]] = {
    "myofibril_spacing_nm": (_ATOM_UM * 1e3, _MUSCLE_UM * 1e3, _SIZE[2]),
    "desmin_filament_diameter_nm": (_ATOM_UM * 1e3, _MUSCLE_UM * 1e3, _SIZE[2]),
    "myofibril_diameter_um": _SIZE, "endomysium_thickness_um": _SIZE, "mesh_depth_um": _SIZE,
    "tendon_length_um": _SIZE,
    **dict.fromkeys(("sl_range_um", "passive_m_um", "passive_lambda_um", "lt_zero_short_um",
                     "lt_zero_long_um", "lt_plateau_start_um", "lt_plateau_end_um", "lt_knee_um",
                     "reference_sl_um", "se_extension_at_p0_um", "ecm_sl_max_um", "ecm_lambda_um"),
                    _LENGTH),
    "desmin_modulus_MPa": _STIFF, "tendon_modulus_MPa": _STIFF,
    **dict.fromkeys(("max_contractile_stress_kPa", "passive_stress_at_m_kPa",
                     "ecm_stress_at_slmax_kPa"), _STRESS),
}


def _f(name: str, desc: str, **limits: float) -> Any:
    return Field(_D[name], description=desc, **limits)


class Params(BaseModel):
    """All model constants. Defaults are the Meyer et al. (2010) set (``parameter_sets``)."""

    model_config = ConfigDict(frozen=True, extra="forbid", validate_default=True, allow_inf_nan=False)

    # --- Table 1 ---
    myofibril_spacing_nm: float = _f("myofibril_spacing_nm", "lateral myofibril spacing = desmin rest length L of Eq 1 [nm]", gt=0)
    myofibril_diameter_um: float = _f("myofibril_diameter_um", "myofibril diameter [um]", gt=0)
    max_contractile_stress_kPa: float = _f("max_contractile_stress_kPa", "maximum contractile stress of a sarcomere [kPa]", gt=0)
    sl_range_um: float = _f("sl_range_um", "initial SL range end-to-centre, delta_SL of Eq 8 [um]", ge=0)
    n_sarcomeres: int = _f("n_sarcomeres", "sarcomeres in series per myofibril (no upper cap: "
                           "the solver's memory estimate is checked before a run)", ge=2)
    n_myofibrils: int = _f("n_myofibrils", "myofibrils in parallel (no upper cap, as n_sarcomeres)", ge=2)
    passive_m_um: float = _f("passive_m_um", "passive tension constant m of Eq 3 [um]", gt=0)
    passive_lambda_um: float = _f("passive_lambda_um", "passive tension constant lambda of Eq 3 [um]", gt=0)
    lt_zero_short_um: float = _f("lt_zero_short_um", "length-tension: zero force below this SL [um]", gt=0)
    lt_zero_long_um: float = _f("lt_zero_long_um", "length-tension: zero force above this SL [um]", gt=0)
    lt_plateau_start_um: float = _f("lt_plateau_start_um", "length-tension plateau start [um]", gt=0)
    lt_plateau_end_um: float = _f("lt_plateau_end_um", "length-tension plateau end [um]", gt=0)
    desmin_modulus_MPa: float = _f("desmin_modulus_MPa", "elastic modulus of a desmin filament [MPa]", ge=0)
    passive_viscosity_kPa_s: float = _f("passive_viscosity_kPa_s", "PVE viscosity, stress per strain rate [kPa s] (= kN s/m^2)", gt=0)
    hill_a_over_p0: float = _f("hill_a_over_p0", "Hill constants a/P0 = b/Vmax [-]", gt=0)
    vmax_L_per_s: float = _f("vmax_L_per_s", "maximum shortening velocity [reference lengths/s]", gt=0)
    ecm_stress_at_slmax_kPa: float = _f("ecm_stress_at_slmax_kPa", "ECM passive stress at SL_max [kPa]", ge=0)
    endomysium_thickness_um: float = _f("endomysium_thickness_um", "endomysium (ECM row) thickness [um]", gt=0)
    tendon_modulus_MPa: float = _f("tendon_modulus_MPa", "tendon elastic modulus [MPa]", gt=0)

    # --- constants the paper leaves open (M-n: docs/reference/model/) ---
    lt_knee_um: float = _f("lt_knee_um", "length-tension ascending-limb knee SL [um] (M-1)", gt=0)
    lt_knee_force: float = _f("lt_knee_force", "length-tension force at the knee [P0] (M-1)", gt=0, lt=1)
    fv_lengthening_slope_ratio: float = _f("fv_lengthening_slope_ratio", "lengthening/shortening FV slope at v=0 (M-2)", ge=1)
    fv_lengthening_max: float = _f("fv_lengthening_max", "eccentric force asymptote [P0] (M-2)", gt=1)
    reference_sl_um: float = _f("reference_sl_um", "reference length L for Vmax and viscosity [um] (M-3)", gt=0)
    se_extension_at_p0_um: float = _f("se_extension_at_p0_um", "series elastic extension at P0 [um] (M-4)", gt=0)
    passive_stress_at_m_kPa: float = _f("passive_stress_at_m_kPa", "myofibril passive stress at SL = m, scale p of Eq 3 [kPa] (M-5)", ge=0)
    lambda_variation: float = _f("lambda_variation", "half-width of the uniform relative variation of lambda (M-6)", ge=0, lt=1)
    ecm_sl_max_um: float = _f("ecm_sl_max_um", "SL_max at which the ECM stress is ecm_stress_at_slmax [um] (M-7)", gt=0)
    ecm_lambda_um: float = _f("ecm_lambda_um", "ECM exponential length constant [um] (M-7)", gt=0)
    mesh_depth_um: float = _f("mesh_depth_um", "out-of-plane depth of the 2D mesh: ECM element area = "
                              "endomysium thickness x depth [um] (M-8)", gt=0)
    tendon_length_um: float = _f("tendon_length_um", "rest length of a tendon element [um] (M-9)", gt=0)
    desmin_filament_diameter_nm: float = _f("desmin_filament_diameter_nm", "desmin filament diameter [nm] (M-10)", gt=0)
    activation_time_constant_s: float = _f("activation_time_constant_s", "Eq 9 ramp constant [s]", gt=0)
    relaxation_time_constant_s: float = _f(
        "relaxation_time_constant_s", "time constant of the exponential fall of the active capacity "
        "after stimulation ends [s] (M-21; only protocols that relax use it)", gt=0)
    placement_sd_links: float = _f("placement_sd_links", "SD of the desmin placement draw [links] (M-11)", gt=0)
    placement_columns: Literal["natural", "rotated"] = _f(
        "placement_columns", "order of the link ids within an interface in the placement vector: "
        "column 1 first, or rolled by half (M-18)")
    geometry: Literal["planar", "hexagonal"] = _f(
        "geometry", "cross-section: the paper's planar sheet of myofibril rows between two ECM rows, "
        "or a 3D hexagonal bundle ringed by ECM rows (M-19)")
    ecm_attachment: Literal["tendon"] = _f("ecm_attachment", "how ECM rows meet the grips (M-12)")
    ecm_model: Literal["exponential", "linear"] = _f("ecm_model", "ECM element law: Eq 3 form or Hookean (M-7)")
    stress_force: Literal["myofibril", "total"] = _f("stress_force", "force that 'stress' divides (M-13)")
    myofibril_section: Literal["circle", "slice"] = _f(
        "myofibril_section", "myofibril cross-section: pi d^2/4 ('circle') or d x mesh depth ('slice') (M-17)")

    @field_validator(*HARD_LIMITS)
    @classmethod
    def _within_physical_limits(cls, value: float, info: ValidationInfo) -> float:
        low, high, limit = HARD_LIMITS[info.field_name]
        if not low <= value <= high:
            raise ValueError(f"{value:g} lies beyond a physical limit ({limit}: allowed "
                             f"{low:g}-{high:g}), not merely outside its plausible range")
        return value

    @model_validator(mode="after")
    def _check_order(self) -> Params:
        lt = [self.lt_zero_short_um, self.lt_knee_um, self.lt_plateau_start_um,
              self.lt_plateau_end_um, self.lt_zero_long_um]
        if any(b <= a for a, b in zip(lt, lt[1:])):
            raise ValueError(
                "length-tension breakpoints must increase: lt_zero_short_um < lt_knee_um < "
                f"lt_plateau_start_um < lt_plateau_end_um < lt_zero_long_um (got {lt})")
        if self.ecm_model == "linear" and self.ecm_sl_max_um <= self.reference_sl_um:
            raise ValueError(
                "ecm_sl_max_um must exceed reference_sl_um for ecm_model = 'linear' (the Hookean ECM is "
                f"stress-free at its initial length; got {self.ecm_sl_max_um} <= {self.reference_sl_um})")
        self.derived()  # finite inputs can still overflow or vanish in the unit conversion
        return self

    # ------------------------------------------------------------------
    @classmethod
    def create(cls, **values: Any) -> Params:
        """Build a parameter set, raising :class:`ParameterError` naming each bad field."""
        try:
            return cls(**values)
        except ValidationError as exc:
            raise ParameterError.from_pydantic(exc, "parameter") from None

    def replace(self, **changes: Any) -> Params:
        """A copy with some values changed (validated)."""
        return Params.create(**{**self.model_dump(), **changes})

    def derived(self) -> Derived:
        return Derived.from_params(self)


@dataclass(frozen=True)
class Derived:
    """Parameters converted to the simulator's internal units (um, s, nN)."""

    area_myofibril_um2: float
    area_ecm_um2: float
    p0_nN: float                    # isometric CE force of one sarcomere
    se_stiffness_nN_per_um: float   # M-4
    vmax_um_per_s: float
    c_myofibril_nNs_per_um: float   # viscosity coefficient of one sarcomere PVE
    c_ecm_nNs_per_um: float
    c_tendon_nNs_per_um: float
    c_tendon_ecm_nNs_per_um: float
    p_myofibril_nN: float           # Eq 3 scale p at SL = m
    p_ecm_nN: float                 # ECM scale at SL = ecm_sl_max
    k_tendon_nN_per_um: float
    k_tendon_ecm_nN_per_um: float
    k_desmin_nN_per_um: float
    k_ecm_linear_nN_per_um: float   # Hookean ECM element: 743 kPa at SL_max (M-7)
    desmin_rest_um: float
    fv_kappa: float                 # shape of the lengthening branch (M-2)
    lt_points_um: tuple[float, ...]
    lt_values: tuple[float, ...]

    @classmethod
    def from_params(cls, p: Params) -> Derived:
        """Convert, raising ValueError naming the fields of a constant that overflows, or that
        vanishes where the equations divide by it (lengths, areas, forces, stiffnesses)."""
        try:
            derived = cls._convert(p)
        except (OverflowError, ZeroDivisionError) as exc:
            raise ValueError(f"the unit conversion fails ({exc}): a value many orders of "
                             "magnitude outside its plausible range (`fiber params`)") from None
        for name, value in vars(derived).items():
            if not isinstance(value, float):
                continue
            must_be_positive = name not in MAY_VANISH
            if not math.isfinite(value) or (must_be_positive and value <= 0.0):
                fields = ", ".join(DERIVED_FROM[name])
                raise ValueError(
                    f"derived constant {name} = {value:g} from {fields}: "
                    f"{'overflows' if not math.isfinite(value) else 'vanishes'} in the simulator's "
                    "units (um, s, nN); a value many orders of magnitude outside its plausible "
                    "range (`fiber params`)")
        return derived

    @classmethod
    def _convert(cls, p: Params) -> Derived:
        if p.myofibril_section == "slice":  # M-17: a 2D slice of the mesh depth
            a_myo = p.myofibril_diameter_um * p.mesh_depth_um
        else:
            a_myo = math.pi * _square(p.myofibril_diameter_um / 2)
        a_ecm = p.endomysium_thickness_um * p.mesh_depth_um
        eta = p.passive_viscosity_kPa_s  # kPa s == nN s / um^2
        p0 = p.max_contractile_stress_kPa * a_myo
        vmax = p.vmax_L_per_s * p.reference_sl_um
        # dg/dw at w = v/Vmax = 0: Hill shortening slope 1 + 1/(a/P0); lengthening is `ratio` x it
        lengthening_slope = p.fv_lengthening_slope_ratio * (1 + 1 / p.hill_a_over_p0)
        desmin_rest = p.myofibril_spacing_nm * 1e-3
        a_desmin = math.pi * _square(p.desmin_filament_diameter_nm * 1e-3 / 2)
        return cls(
            area_myofibril_um2=a_myo,
            area_ecm_um2=a_ecm,
            p0_nN=p0,
            se_stiffness_nN_per_um=p0 / p.se_extension_at_p0_um,
            vmax_um_per_s=vmax,
            c_myofibril_nNs_per_um=eta * a_myo / p.reference_sl_um,
            c_ecm_nNs_per_um=eta * a_ecm / p.reference_sl_um,
            c_tendon_nNs_per_um=eta * a_myo / p.tendon_length_um,
            c_tendon_ecm_nNs_per_um=eta * a_ecm / p.tendon_length_um,
            p_myofibril_nN=p.passive_stress_at_m_kPa * a_myo,
            p_ecm_nN=p.ecm_stress_at_slmax_kPa * a_ecm,
            k_tendon_nN_per_um=p.tendon_modulus_MPa * 1e3 * a_myo / p.tendon_length_um,
            k_tendon_ecm_nN_per_um=p.tendon_modulus_MPa * 1e3 * a_ecm / p.tendon_length_um,
            k_desmin_nN_per_um=p.desmin_modulus_MPa * 1e3 * a_desmin / desmin_rest,
            k_ecm_linear_nN_per_um=p.ecm_stress_at_slmax_kPa * a_ecm
            / (p.ecm_sl_max_um - p.reference_sl_um),
            desmin_rest_um=desmin_rest,
            fv_kappa=lengthening_slope / (p.fv_lengthening_max - 1) - 1,
            lt_points_um=(p.lt_zero_short_um, p.lt_knee_um, p.lt_plateau_start_um,
                          p.lt_plateau_end_um, p.lt_zero_long_um),
            lt_values=(0.0, p.lt_knee_force, 1.0, 1.0, 0.0),
        )


def _square(x: float) -> float:
    """x ** 2, inf where it overflows (float ** raises where * gives inf), so that the check of
    the derived constants names the fields; ``x * x`` would round differently from ``x ** 2``."""
    try:
        return x ** 2
    except OverflowError:
        return math.inf


# The fields each derived constant is formed from, named when one overflows or vanishes.
_AREA = ("myofibril_diameter_um", "mesh_depth_um", "myofibril_section")
_ECM_AREA = ("endomysium_thickness_um", "mesh_depth_um")
DERIVED_FROM: dict[str, tuple[str, ...]] = {
    "area_myofibril_um2": _AREA,
    "area_ecm_um2": _ECM_AREA,
    "p0_nN": ("max_contractile_stress_kPa", *_AREA),
    "se_stiffness_nN_per_um": ("max_contractile_stress_kPa", *_AREA, "se_extension_at_p0_um"),
    "vmax_um_per_s": ("vmax_L_per_s", "reference_sl_um"),
    "c_myofibril_nNs_per_um": ("passive_viscosity_kPa_s", *_AREA, "reference_sl_um"),
    "c_ecm_nNs_per_um": ("passive_viscosity_kPa_s", *_ECM_AREA, "reference_sl_um"),
    "c_tendon_nNs_per_um": ("passive_viscosity_kPa_s", *_AREA, "tendon_length_um"),
    "c_tendon_ecm_nNs_per_um": ("passive_viscosity_kPa_s", *_ECM_AREA, "tendon_length_um"),
    "p_myofibril_nN": ("passive_stress_at_m_kPa", *_AREA),
    "p_ecm_nN": ("ecm_stress_at_slmax_kPa", *_ECM_AREA),
    "k_tendon_nN_per_um": ("tendon_modulus_MPa", *_AREA, "tendon_length_um"),
    "k_tendon_ecm_nN_per_um": ("tendon_modulus_MPa", *_ECM_AREA, "tendon_length_um"),
    "k_desmin_nN_per_um": ("desmin_modulus_MPa", "desmin_filament_diameter_nm", "myofibril_spacing_nm"),
    "k_ecm_linear_nN_per_um": ("ecm_stress_at_slmax_kPa", *_ECM_AREA, "ecm_sl_max_um", "reference_sl_um"),
    "desmin_rest_um": ("myofibril_spacing_nm",),
    "fv_kappa": ("fv_lengthening_slope_ratio", "hill_a_over_p0", "fv_lengthening_max"),
}
# Derived constants that may be zero: the passive scales and the desmin and ECM springs (a
# fiber without passive tension, desmin stiffness or ECM stress is a valid thought experiment),
# and the FV shape (kappa = 0 is a straight lengthening branch)
MAY_VANISH = frozenset({"p_myofibril_nN", "p_ecm_nN", "k_desmin_nN_per_um",
                        "k_ecm_linear_nN_per_um", "fv_kappa"})

# Fields that only act through desmin links (Eq 1 rest length and spring constant, placement):
# a run without links does not depend on them, one with all links not on the placement.
DESMIN_FIELDS = frozenset({"desmin_modulus_MPa", "desmin_filament_diameter_nm",
                           "myofibril_spacing_nm", "placement_sd_links", "placement_columns"})
PLACEMENT_FIELDS = frozenset({"placement_sd_links", "placement_columns"})
# Fields the model curves of Fig 2 read (fiber.studies.paper.figures.fig2: the passive laws of myofibrils and
# ECM and the length-tension curve); the workflow passes only these to that figure's job. Kept
# here, not in fiber.studies.paper.figures, so the Snakefile need not import matplotlib.pyplot to read it.
FIG2_FIELDS = (
    "myofibril_diameter_um", "max_contractile_stress_kPa", "n_myofibrils", "passive_m_um",
    "passive_lambda_um", "passive_stress_at_m_kPa", "lt_zero_short_um", "lt_knee_um",
    "lt_knee_force", "lt_plateau_start_um", "lt_plateau_end_um", "lt_zero_long_um",
    "ecm_stress_at_slmax_kPa", "ecm_sl_max_um", "ecm_lambda_um", "endomysium_thickness_um",
    "mesh_depth_um", "ecm_model", "reference_sl_um", "myofibril_section",
)


def relevant_fields(desmin_fraction: float) -> list[str]:
    """Names of the parameters a run with this desmin fraction depends on (for rerun tracking)."""
    skip = DESMIN_FIELDS if desmin_fraction == 0.0 else (
        PLACEMENT_FIELDS if desmin_fraction == 1.0 else frozenset())
    return [name for name in Params.model_fields if name not in skip]


def units() -> dict[str, str]:
    """Field name -> description (with units), for ``fiber params``."""
    return {name: f.description or "" for name, f in Params.model_fields.items()}
