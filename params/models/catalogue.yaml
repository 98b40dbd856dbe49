# The catalogue model of chapter 6: datasheet values only (section 6.5).
/**:
  ros__parameters:
    valve:
      d3fp:
        natural_frequency: 150.0        # Hz, section 6.5.4 (+-40 % travel)
        flow_table: [0.0, 0.08974, 0.1795, 0.2692, 0.3718, 0.4872, 0.6282, 0.7564, 0.8718, 0.9487, 1.0]
        table_tuning: [0.0, 0.0, 0.0, 0.0, 0.0]
        return_edge: [1.0, 1.0, 1.0]    # symmetric lands
    motor:
      volumetric_efficiency: 0.96       # section 6.5.2
      hydromechanical_efficiency: 0.96
      viscous_friction: 0.0             # d = 0, eq 6.9
      coulomb_friction: 0.0
