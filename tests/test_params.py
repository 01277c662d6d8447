"""The parameter set: paper defaults, unit conversions, and field-named validation errors."""

import math

import pytest

import fiber
from fiber.model.parameter_sets import meyer2010
from fiber.model.params import relevant_fields


def test_defaults_are_table1():
    p = fiber.Params()
    for name, value in meyer2010.TABLE1.items():
        assert getattr(p, name) == value
    assert len(meyer2010.TABLE1) == 19  # 17 rows; the two LT widths take two fields each


@pytest.mark.parametrize("section, area", [("slice", 0.6 * 0.6), ("circle", math.pi * 0.3 ** 2)])
def test_derived_units(section, area):
    d = fiber.Params(myofibril_section=section).derived()  # area in um^2 (M-17)
    assert d.area_myofibril_um2 == pytest.approx(area)
    assert d.p0_nN == pytest.approx(368.0 * area)  # 1 kPa = 1 nN/um^2
    assert d.vmax_um_per_s == pytest.approx(4.0 * 2.2)
    assert d.c_myofibril_nNs_per_um == pytest.approx(0.8 * area / 2.2)
    # desmin: 3.7 MPa x pi (5 nm)^2 / 19 nm
    assert d.k_desmin_nN_per_um == pytest.approx(3.7e3 * math.pi * 0.005 ** 2 / 0.019)
    assert d.k_tendon_nN_per_um == pytest.approx(500e3 * area / 10.0)


@pytest.mark.parametrize("field, value, needle", [
    ("desmin_modulus_MPa", -1.0, "desmin_modulus_MPa"),
    ("n_sarcomeres", 1, "n_sarcomeres"),
    ("n_myofibrils", 1, "n_myofibrils"),
    ("lambda_variation", 1.5, "lambda_variation"),
    ("ecm_attachment", "glue", "ecm_attachment"),
    ("myofibril_section", "square", "myofibril_section"),
    ("ecm_sl_max_um", 2.0, "ecm_sl_max_um"),
    ("no_such_parameter", 1.0, "unknown field"),
])
def test_bad_values_name_the_field(field, value, needle):
    with pytest.raises(fiber.ParameterError, match=needle):
        fiber.Params.create(**{field: value})


def test_length_tension_order_is_checked():
    with pytest.raises(fiber.ParameterError, match="length-tension breakpoints"):
        fiber.Params.create(lt_plateau_start_um=2.5)


def test_replace_validates():
    p = fiber.Params().replace(desmin_modulus_MPa=5.0)
    assert p.desmin_modulus_MPa == 5.0
    with pytest.raises(fiber.ParameterError):
        p.replace(tendon_modulus_MPa=0)


def test_relevant_fields():
    assert "desmin_modulus_MPa" not in relevant_fields(0.0)
    assert "desmin_modulus_MPa" in relevant_fields(1.0)
    assert "placement_sd_links" not in relevant_fields(1.0)
    assert "placement_sd_links" in relevant_fields(0.5)
    assert "max_contractile_stress_kPa" in relevant_fields(0.0)


def test_protocol_and_desmin_validation():
    with pytest.raises(fiber.ParameterError, match="sl_end_um"):
        fiber.PassiveStretch.create(sl_end_um=2.0)
    with pytest.raises(fiber.ParameterError, match="placement"):
        fiber.Desmin.create(fraction=0.5, placement="edges")
    with pytest.raises(fiber.ParameterError, match="fraction"):
        fiber.Desmin.parse("1.2")
    assert fiber.Desmin.parse("null").fraction == 0.0
    assert fiber.Desmin.parse("wt").label == "wt"


FLOAT_PARAMS = [name for name, f in fiber.Params.model_fields.items() if f.annotation is float]


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan, "inf", "nan"])
@pytest.mark.parametrize("field", FLOAT_PARAMS)
def test_non_finite_parameters_are_refused_by_name(field, value):
    with pytest.raises(fiber.ParameterError, match=rf"parameter '{field}': .*finite"):
        fiber.Params.create(**{field: value})


def test_overflowing_derived_constants_are_refused():
    with pytest.raises(fiber.ParameterError, match="c_myofibril_nNs_per_um"):
        fiber.Params.create(passive_viscosity_kPa_s=1e308, mesh_depth_um=1e3)


@pytest.mark.parametrize("cls, field", [
    (cls, name) for cls in (fiber.PassiveStretch, fiber.FixedEnd, fiber.Desmin)
    for name, f in cls.model_fields.items() if f.annotation is float])
@pytest.mark.parametrize("value", [math.inf, math.nan, "-inf"])
def test_non_finite_protocol_and_desmin_fields_are_refused_by_name(cls, field, value):
    with pytest.raises(fiber.ParameterError, match=rf"'{field}': .*finite"):
        cls.create(**{field: value})


def test_protocol_dict_refuses_non_finite():
    from fiber.model.protocols import protocol_from_dict
    with pytest.raises(fiber.ParameterError, match="sl_activation_um.*finite"):
        protocol_from_dict({"kind": "fixed-end", "sl_activation_um": "inf"})
