# The project's regulator on the rig case of rig_500kg_heave1: model-based
# feedforward on the heave rate the MRU measures (age-compensated), PI on
# the hook position with a faster integral, and velocity feedback from the
# encoder speed. Same rig, load, heave and valve as the thesis' test 1.
/**:
  ros__parameters:
    model: calibrated
    payload:
      mass: 500.0
    hpu:
      supply_pressure: 260.0e+5
      tank_pressure: 1.0e+5
    heave:
      kind: sine
      application: rig
      amplitude: 1.0
      frequency: 0.1
    regulator:
      strategy: enhanced
      kp: 20.0      # 1/m of hook position (2000 %/m)
      ti: 0.3       # s
      kv: 0.5       # s/m of hook speed error
    sim:
      duration: 60.0
