//! The whole suite in one process: heave source, regulator, valve driver and
//! plant, one tick per control period, deterministic for its configuration.
//! Each tick reads the plant's sensors at t, runs the regulator and the
//! driver, holds the valve signal over [t, t + dt] and integrates the plant.

use crate::config::Config;
use crate::control::{regulator_for, DriveOutput, HeaveInput, Regulator, RegulatorInput, RegulatorOutput, ValveDriver};
use crate::error::StepError;
use crate::heave::{Application, HeaveSample, SimulatedMru, VesselMotion};
use crate::params::ParamError;
use crate::plant::sensors::Measurements;
use crate::plant::{Plant, Truth};
use crate::summary::{Summary, SummaryBuilder};

/// What happened in one tick, at its start time (SI).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Record {
    pub t: f64,
    pub heave: HeaveSample,
    pub truth: Truth,
    pub measured: Measurements,
    pub command: RegulatorOutput,
    pub drive: DriveOutput,
    /// Payload displacement from rest; on the rig, hook displacement plus the
    /// simulated heave, as the PLC computed it. m.
    pub deviation: f64,
}

impl Record {
    /// The columns of `ahc sim --csv`, SI units
    /// (s, m, m/s, m, m, -, -, Pa x4, rad/s, m^3/s, N m, N, -, -).
    pub const CSV_HEADER: &'static str =
        "t,heave,heave_rate,payload_z,deviation,valve_cmd,spool,p_supply,p_tank,p_a,p_b,motor_speed,motor_flow,motor_torque,wire_force,ffw,fb";

    pub fn csv_row(&self) -> String {
        let o = &self.truth.outputs;
        let values = [
            self.t,
            self.heave.z,
            self.heave.rate,
            self.truth.payload_z,
            self.deviation,
            self.command.demand,
            self.truth.spool,
            self.measured.p_supply,
            self.measured.p_tank,
            o.p_motor_a,
            o.p_motor_b,
            self.truth.motor_speed,
            o.motor_flow,
            o.motor_torque,
            o.wire_force,
            self.command.ffw,
            self.command.fb,
        ];
        values.iter().map(|v| format!("{v:.9e}")).collect::<Vec<_>>().join(",")
    }
}

pub struct Simulation {
    plant: Plant,
    regulator: Regulator,
    driver: ValveDriver,
    /// The crane tip's heave as it is (for the deviation on the rig).
    heave: VesselMotion,
    /// The heave as the MRU reports it to the regulator: exactly and every
    /// tick with the default `mru.*`, else sampled at `mru.rate` and held.
    mru: SimulatedMru,
    mru_every: u64,
    mru_held: HeaveInput,
    application: Application,
    dt: f64,
    tick: u64,
    summary: SummaryBuilder,
    /// The last tick's record, rewritten in place each tick.
    record: Record,
}

impl Simulation {
    /// `open_loop_csv`: the text of `regulator.open_loop_csv` when that profile is used.
    pub fn new(cfg: &Config, open_loop_csv: Option<&str>) -> Result<Self, ParamError> {
        let mru = SimulatedMru::new(&cfg.heave, &cfg.mru)?;
        let dt = cfg.sim.control_period;
        let mru_every = if mru.is_ideal() { 1 } else { (1.0 / (cfg.mru.rate * dt)).round().max(1.0) as u64 };
        Ok(Simulation {
            plant: Plant::new(cfg)?,
            regulator: regulator_for(cfg, open_loop_csv)?,
            driver: ValveDriver::new(cfg.valve.kind, &cfg.driver)?,
            heave: VesselMotion::new(&cfg.heave, &cfg.mru.rao, cfg.mru.lever_arm)?,
            mru,
            mru_every,
            mru_held: HeaveInput { z: 0.0, rate: None, accel: None, valid: false, stamp: 0.0 },
            application: cfg.heave.application,
            dt,
            tick: 0,
            summary: SummaryBuilder::new(cfg),
            record: Record::default(),
        })
    }

    pub fn time(&self) -> f64 {
        self.tick as f64 * self.dt
    }

    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    pub fn plant_mut(&mut self) -> &mut Plant {
        &mut self.plant
    }

    /// One control period; returns what happened at its start.
    pub fn step(&mut self) -> Result<&Record, StepError> {
        let t = self.time();
        let r = &mut self.record;
        r.t = t;
        r.heave = self.heave.sample(t).tip;
        r.measured = self.plant.read();
        let (heave, measured) = (r.heave, r.measured);
        if self.tick.is_multiple_of(self.mru_every) {
            // An ideal MRU reports the heave as it is: no need to sample it twice.
            let (m, valid) = if self.mru.is_ideal() {
                (heave, true)
            } else {
                let m = self.mru.sample(t);
                (m.heave, m.valid)
            };
            self.mru_held = HeaveInput { z: m.z, rate: Some(m.rate), accel: Some(m.accel), valid, stamp: t };
        }
        let input = RegulatorInput {
            heave: Some(self.mru_held),
            p_supply: measured.p_supply,
            p_a: measured.p_a,
            p_b: measured.p_b,
            motor_angle: measured.motor_angle,
            motor_speed: measured.motor_speed,
        };
        r.command = self.regulator.update(t, self.dt, &input);
        self.driver.command(t, r.command.demand);
        r.drive = self.driver.output(t);
        r.truth = self.plant.truth();
        r.deviation = match self.application {
            Application::Vessel => r.truth.displacement,
            Application::Rig => r.truth.displacement + heave.z,
        };
        self.summary.add(r);
        self.plant.write(&r.drive.signal);
        self.plant.advance(self.dt)?;
        self.tick += 1;
        Ok(&self.record)
    }

    /// Runs until `duration`, handing every record to `each`.
    pub fn run(&mut self, duration: f64, mut each: impl FnMut(&Record)) -> Result<Summary, StepError> {
        let ticks = (duration / self.dt).round() as u64;
        while self.tick < ticks {
            each(self.step()?);
        }
        Ok(self.summary())
    }

    pub fn summary(&self) -> Summary {
        self.summary.finish(self.plant.solver_stats())
    }
}
