# AHC with the Danfoss PVG120 instead of the servo valve, which the thesis
# could not test on the rig (no over-centre valve, section 7.5.1): closed
# centre with its +-25 % dead band (jumped by the linearisation), 10 bar
# pressure compensator, PVES reaction times. Rig case 1 otherwise, with the
# project's regulator.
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
    valve:
      kind: pvg120
    regulator:
      strategy: enhanced
      kp: 20.0
      ti: 0.3
      kv: 0.5
    sim:
      duration: 60.0
