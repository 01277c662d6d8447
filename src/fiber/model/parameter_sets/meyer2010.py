"""Parameter set of Meyer, Kiss, Ward, Morgan, Kellermayer & Lieber (2010).

"Theoretical predictions of the effects of force transmission by desmin on intersarcomere
dynamics", Biophys J 98:258-266, doi:10.1016/j.bpj.2009.10.014.

The first block is Table 1 of the paper (17 parameters). The second block holds every
constant the paper leaves open; each is justified by the model-reference entry its comment
names (``M-<n>``: docs/reference/model/m-<nn>.md). Units are part of every key.
"""

CITATION = (
    "Meyer GA, Kiss B, Ward SR, Morgan DL, Kellermayer MSZ, Lieber RL (2010). Theoretical "
    "predictions of the effects of force transmission by desmin on intersarcomere dynamics. "
    "Biophys J 98:258-266. doi:10.1016/j.bpj.2009.10.014"
)

TABLE1 = {
    "myofibril_spacing_nm": 19.0,
    "myofibril_diameter_um": 0.6,
    "max_contractile_stress_kPa": 368.0,
    "sl_range_um": 0.2,
    "n_sarcomeres": 200,
    "n_myofibrils": 10,
    "passive_m_um": 5.5,
    "passive_lambda_um": 0.5,
    "lt_zero_short_um": 1.27,
    "lt_zero_long_um": 3.9,
    "lt_plateau_start_um": 2.1,
    "lt_plateau_end_um": 2.45,
    "desmin_modulus_MPa": 3.7,
    "passive_viscosity_kPa_s": 0.8,
    "hill_a_over_p0": 0.2,
    "vmax_L_per_s": 4.0,
    "ecm_stress_at_slmax_kPa": 743.0,
    "endomysium_thickness_um": 0.1,
    "tendon_modulus_MPa": 500.0,
}

OPEN_CHOICES = {
    "lt_knee_um": 1.68,  # M-1 (paper text, Fig 2)
    "lt_knee_force": 0.72,  # M-1
    "fv_lengthening_slope_ratio": 6.0,  # M-2 (paper text)
    "fv_lengthening_max": 1.8,  # M-2
    "reference_sl_um": 2.2,  # M-3 L in Vmax [L/s] and in strain-rate viscosity
    "se_extension_at_p0_um": 0.01,  # M-4 series elastic stiffness
    "passive_stress_at_m_kPa": 370.0,  # M-5 scale p of Eq 3 (stress at SL = m)
    "lambda_variation": 0.05,  # M-6 5% uniform variation of lambda
    "ecm_sl_max_um": 2.45,  # M-7 SL_max where the ECM carries 743 kPa (end of the LT plateau)
    "ecm_lambda_um": 0.5,  # M-7 ECM exponential length constant
    "mesh_depth_um": 0.6,  # M-8 out-of-plane depth of the 2D mesh (ECM strip, slice myofibril)
    "tendon_length_um": 10.0,  # M-9 rest length of each tendon element
    "desmin_filament_diameter_nm": 10.0,  # M-10 desmin spring k = E*A/L
    "activation_time_constant_s": 0.005,  # Eq 9
    "relaxation_time_constant_s": 0.02,  # M-21 exponential decay after stimulation ends
    "placement_sd_links": 200.0,  # M-11 SD of the placement draw (Results)
    "placement_columns": "natural",  # M-18 order of the link ids within an interface
    "geometry": "planar",  # M-19 the paper's 2D sheet (or a 3D hexagonal bundle)
    "ecm_attachment": "tendon",  # M-12 how ECM rows meet the grips
    "ecm_model": "linear",  # M-7 ECM element law (Hookean, modulus 6.5 MPa)
    "stress_force": "myofibril",  # M-13 which force "stress" divides
    "myofibril_section": "slice",  # M-17 myofibril area: 2D slice d x depth (or circle)
}

# Plausible range [low, high] of every physical constant, in the units of its key, with the
# basis in a few words (P-1..P-3, docs/reference/model/). A value outside its
# range is allowed but warned about (fiber.model.plausibility). Every range holds the default and
# its +-10 % Table 1 perturbation. Mesh sizes (n_*) and structural choices have no range.
PLAUSIBLE_RANGES = {
    "myofibril_spacing_nm": (10.0, 50.0, "P-1: interfibrillar Z-disk gap in EM, tens of nm"),
    "myofibril_diameter_um": (0.4, 2.0, "P-1: mammalian myofibrils 0.5-2 um"),
    "max_contractile_stress_kPa": (150.0, 600.0, "P-1: specific tension of mammalian fibers and myofibrils"),
    "sl_range_um": (0.0, 0.4, "P-1: end-to-centre SL differences reported in fibers"),
    "passive_m_um": (4.0, 7.0, "P-1: Eq 3 fits to mouse fiber passive curves"),
    "passive_lambda_um": (0.2, 1.0, "P-1: Eq 3 fits to mouse fiber passive curves"),
    "lt_zero_short_um": (1.1, 1.45, "P-1: thick filament length plus Z-disk (mouse ~1.6 um thick filaments)"),
    "lt_zero_long_um": (3.5, 4.3, "P-1: thick + 2 thin filaments (mouse 3.9 um)"),
    "lt_plateau_start_um": (1.9, 2.3, "P-1: 2 thin filaments + Z-disk"),
    "lt_plateau_end_um": (2.2, 2.7, "P-1: plateau end = plateau start + bare zone"),
    "desmin_modulus_MPa": (1.0, 20.0, "P-1: Table 1 (3.7) to intermediate-filament stretching (Kreplak 2008)"),
    "passive_viscosity_kPa_s": (0.1, 5.0, "P-1: fiber viscosity of order 1 kPa s (Mutungi & Ranatunga 1996)"),
    "hill_a_over_p0": (0.1, 0.5, "P-1: Hill a/P0 of fast and slow fibers"),
    "vmax_L_per_s": (2.0, 12.0, "P-1: mouse fast fibers 4-10 L/s"),
    "ecm_stress_at_slmax_kPa": (100.0, 2000.0, "P-1: Table 1 confidence 1; basement membrane data"),
    "endomysium_thickness_um": (0.05, 0.5, "P-1: endomysium and basal lamina 0.05-0.5 um"),
    "tendon_modulus_MPa": (100.0, 1500.0, "P-1: tendon and aponeurosis 0.1-1.5 GPa"),
    "lt_knee_um": (1.55, 1.8, "P-2: M-1, the ascending-limb knee"),
    "lt_knee_force": (0.6, 0.85, "P-2: M-1"),
    "fv_lengthening_slope_ratio": (2.0, 8.0, "P-2: M-2, eccentric slope 2-8x the concentric one"),
    "fv_lengthening_max": (1.3, 2.0, "P-2: M-2, eccentric plateau 1.3-2 P0"),
    "reference_sl_um": (2.0, 2.6, "P-2: M-3, resting SL"),
    "se_extension_at_p0_um": (0.004, 0.05, "P-2: M-4, cross-bridge only to a lumped SE (2 % SL)"),
    "passive_stress_at_m_kPa": (300.0, 1500.0, "P-2: M-5, a few kPa at 3 um"),
    "lambda_variation": (0.0, 0.1, "P-2: M-6"),
    "ecm_sl_max_um": (2.2, 5.0, "P-2: M-7, the SL where the ECM carries its Table 1 stress"),
    "ecm_lambda_um": (0.2, 1.0, "P-2: M-7"),
    "mesh_depth_um": (0.3, 2.0, "P-2: M-8, about one myofibril diameter"),
    "tendon_length_um": (1.0, 100.0, "P-2: M-9"),
    "desmin_filament_diameter_nm": (8.0, 12.0, "P-2: M-10, intermediate filaments"),
    "activation_time_constant_s": (0.001, 0.03, "P-2: Eq 9, tetanic rise times of mouse fibers"),
    "relaxation_time_constant_s": (0.005, 0.1, "P-2: M-21, tetanic half-relaxation of mouse fibers"),
    "placement_sd_links": (50.0, 1000.0, "P-2: M-11, the paper's 200"),
}


# Plausible range [low, high] of every derived reading the calibration sets (G-1,
# G-6), in the unit its key names, with the basis. A reading combines several constants (the
# passive stress at 3 um is p, m and lambda together), so constants in range do not make a
# plausible fiber; the readings' ranges decide where both exist (fiber.studies.paper.validation
# computes each reading, the global study samples them as factors).
PLAUSIBLE_READINGS = {
    "ecm_modulus_at_3um_MPa": (
        1.0, 20.0, "basement membrane and sarcolemma moduli reported in the literature. Reading "
        "743 kPa as the stress at the end of the passive stretch (5 um) gives 0.6 MPa, which is "
        "below this range as the paper says its value is, but cannot produce the paper's deficit "
        "(docs/explanation/evidence/calibration.md)"),
    "passive_stress_at_3um_kPa": (2.0, 10.0, "mouse single fibers carry a few kPa at 3 um"),
    "se_extension_at_p0_nm": (4.0, 12.0, "cross-bridge and filament compliance, 2-6 nm per half-sarcomere"),
    "desmin_spring_nN_per_um": (10.0, 62.0, "one filament, 3.7-15 MPa, 8-12 nm diameter"),
}
