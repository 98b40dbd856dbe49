# An irregular sea on a vessel: JONSWAP Hs 1.5 m, Tp 8 s, gamma 3.3 (seed 1)
# moving the sheave, 500 kg, the calibrated rig model at 260 bar, the
# project's regulator (as rig_500kg_heave1_enhanced). Ten minutes of sea.
/**:
  ros__parameters:
    model: calibrated
    payload:
      mass: 500.0
    hpu:
      supply_pressure: 260.0e+5
      tank_pressure: 1.0e+5
    heave:
      kind: jonswap
      application: vessel
      hs: 1.5
      tp: 8.0
      gamma: 3.3
      seed: 1
    regulator:
      strategy: enhanced
      kp: 20.0
      ti: 0.3
      kv: 0.5
    sim:
      duration: 600.0
