# The calibrated model of chapter 8 (section 8.4): the parameters that differ
# from the catalogue model. Loaded when a parameter file sets `model: calibrated`
# (the default); any later file or override wins over it.
/**:
  ros__parameters:
    valve:
      d3fp:
        natural_frequency: 100.0        # Hz, Appendix A servo valve block
        flow_table: [0.0, 0.08974, 0.1795, 0.2692, 0.3718, 0.4872, 0.6282, 0.7564, 0.8718, 0.9487, 1.0]
        table_tuning: [0.048, 0.048, 0.049, 0.049, 0.049]   # c1..c5, section 8.4.3
        return_edge: [0.4, 1.23, 1.55]  # PRet_1..3, eq 8.5/8.6, section 8.4.2
    motor:
      volumetric_efficiency: 0.975      # raised in calibration (section 8.5)
      hydromechanical_efficiency: 1.0   # replaced by the friction model
      viscous_friction: 0.009           # N m s/rad, eq 8.4
      coulomb_friction: 18.3            # N m, eq 8.4
