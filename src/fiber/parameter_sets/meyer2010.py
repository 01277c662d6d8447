"""Parameter set of Meyer, Kiss, Ward, Morgan, Kellermayer & Lieber (2010).

"Theoretical predictions of the effects of force transmission by desmin on intersarcomere
dynamics", Biophys J 98:258-266, doi:10.1016/j.bpj.2009.10.014.

The first block is Table 1 of the paper (17 parameters). The second block holds every
constant the paper leaves open; each is justified in docs/model.md under the heading given
in its comment (``M-<n>``). Units are part of every key.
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
    "placement_sd_links": 200.0,  # M-11 SD of the placement draw (Results)
    "ecm_attachment": "tendon",  # M-12 how ECM rows meet the grips
    "ecm_model": "linear",  # M-7 ECM element law (Hookean, modulus 6.5 MPa)
    "stress_force": "myofibril",  # M-13 which force "stress" divides
    "myofibril_section": "slice",  # M-17 myofibril area: 2D slice d x depth (or circle)
}
