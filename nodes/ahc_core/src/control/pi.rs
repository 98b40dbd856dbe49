//! PI position controller, eq 6.21: U = K (1 + 1/(s Ti)) E, discretised with
//! forward Euler, with conditional integration as anti-windup.

/// Parts of one PI output.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PiOutput {
    pub proportional: f64,
    pub integral: f64,
}

impl PiOutput {
    pub fn total(&self) -> f64 {
        self.proportional + self.integral
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Pi {
    kp: f64,
    /// Integral time, s; 0 disables the integral action (the PLC's AHC_I_SEL).
    ti: f64,
    integral: f64,
    last_increment: f64,
}

impl Pi {
    pub fn new(kp: f64, ti: f64) -> Self {
        Pi { kp, ti, integral: 0.0, last_increment: 0.0 }
    }

    pub fn set_gains(&mut self, kp: f64, ti: f64) {
        self.kp = kp;
        self.ti = ti;
    }

    pub fn update(&mut self, error: f64, dt: f64) -> PiOutput {
        self.last_increment = if self.ti > 0.0 { self.kp * error * dt / self.ti } else { 0.0 };
        self.integral += self.last_increment;
        PiOutput { proportional: self.kp * error, integral: self.integral }
    }

    /// Takes back the last integration when the output it fed saturated in
    /// the direction it pushed (anti-windup).
    pub fn unwind_if_pushing(&mut self, saturation_sign: f64) {
        if self.last_increment * saturation_sign > 0.0 {
            self.integral -= self.last_increment;
            self.last_increment = 0.0;
        }
    }

    pub fn reset(&mut self) {
        self.integral = 0.0;
        self.last_increment = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integral_time_is_the_time_to_repeat_the_proportional_action() {
        let mut pi = Pi::new(2.0, 3.0);
        let mut out = PiOutput::default();
        for _ in 0..3000 {
            out = pi.update(0.5, 1e-3);
        }
        assert!((out.proportional - 1.0).abs() < 1e-12);
        assert!((out.integral - 1.0).abs() < 1e-9, "after Ti the integral equals the P part: {}", out.integral);
    }

    #[test]
    fn anti_windup_holds_the_integral_while_saturated() {
        let mut pi = Pi::new(1.0, 1.0);
        pi.update(1.0, 0.1);
        pi.unwind_if_pushing(1.0);
        assert_eq!(pi.update(0.0, 0.1).integral, 0.0);
        pi.update(-1.0, 0.1);
        pi.unwind_if_pushing(1.0);
        assert!(pi.update(0.0, 0.1).integral < 0.0, "integration away from the limit continues");
    }
}
