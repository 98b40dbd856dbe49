//! Solving with the winch's iteration matrix W = c I - J by its structure.
//!
//! With the states (p_A, p_B, angle, speed, z, v), the Jacobian of
//! [`Winch`](super::winch::Winch) has a fixed pattern: the line pressures
//! depend on each other and on the motor speed only; the angle and height
//! rows hold only their rates (or nothing, braked); the speed row and the
//! payload row couple the mechanics. Eliminating p_A, p_B through their 2x2
//! block and the angle and height through their rates leaves a 2x2 system in
//! speed and payload velocity: about 30 multiply-adds per solve instead of a
//! dense 6x6 (see `ahc bench`). A test checks it against the general
//! [`Inverse`](crate::solver::Inverse) on the model's own Jacobians.

use super::winch::{idx::*, N};
use crate::solver::ShiftedSolve;
use nalgebra::SMatrix;

/// The eliminations of W, ready for right-hand sides.
#[derive(Debug, Clone, Copy)]
pub struct WinchFactor {
    /// The entries of W that the substitutions use.
    w_speed: [f64; N],
    w_velocity_angle: f64,
    w_velocity_z: f64,
    w_angle: f64,
    w_z: f64,
    /// Inverse of the pressure block [[W_aa, W_ab], [W_ba, W_bb]].
    pressure_inv: [[f64; 2]; 2],
    /// Pressure response per unit speed: A^-1 [W_aw, W_bw].
    pressure_per_speed: [f64; 2],
    /// Angle per unit speed W_tw / W_tt, height per unit velocity W_zv / W_zz.
    angle_per_speed: f64,
    height_per_velocity: f64,
    /// Inverse of the reduced 2x2 system in (speed, velocity).
    reduced_inv: [[f64; 2]; 2],
}

fn inverse2(m: [[f64; 2]; 2]) -> Option<[[f64; 2]; 2]> {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let scale = m[0][0].abs().max(m[1][1].abs()).max(m[0][1].abs()).max(m[1][0].abs());
    if !(det.abs() > 1e-13 * scale * scale) || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    Some([[m[1][1] * inv, -m[0][1] * inv], [-m[1][0] * inv, m[0][0] * inv]])
}

impl ShiftedSolve<N> for WinchFactor {
    fn factor(jacobian: &SMatrix<f64, N, N>, shift: f64) -> Option<Self> {
        let w = |r: usize, c: usize| if r == c { shift - jacobian[(r, c)] } else { -jacobian[(r, c)] };
        let pressure_inv = inverse2([[w(P_A, P_A), w(P_A, P_B)], [w(P_B, P_A), w(P_B, P_B)]])?;
        let (waw, wbw) = (w(P_A, SPEED), w(P_B, SPEED));
        let pressure_per_speed =
            [pressure_inv[0][0] * waw + pressure_inv[0][1] * wbw, pressure_inv[1][0] * waw + pressure_inv[1][1] * wbw];
        let (w_angle, w_z) = (w(ANGLE, ANGLE), w(Z, Z));
        if w_angle == 0.0 || w_z == 0.0 {
            return None;
        }
        let angle_per_speed = w(ANGLE, SPEED) / w_angle;
        let height_per_velocity = w(Z, VELOCITY) / w_z;
        let w_speed: [f64; N] = std::array::from_fn(|c| w(SPEED, c));
        let (w_velocity_angle, w_velocity_z) = (w(VELOCITY, ANGLE), w(VELOCITY, Z));
        let reduced = [
            [
                w_speed[SPEED]
                    - w_speed[P_A] * pressure_per_speed[0]
                    - w_speed[P_B] * pressure_per_speed[1]
                    - w_speed[ANGLE] * angle_per_speed,
                w_speed[VELOCITY] - w_speed[Z] * height_per_velocity,
            ],
            [
                w(VELOCITY, SPEED) - w_velocity_angle * angle_per_speed,
                w(VELOCITY, VELOCITY) - w_velocity_z * height_per_velocity,
            ],
        ];
        let reduced_inv = inverse2(reduced)?;
        Some(WinchFactor {
            w_speed,
            w_velocity_angle,
            w_velocity_z,
            w_angle,
            w_z,
            pressure_inv,
            pressure_per_speed,
            angle_per_speed,
            height_per_velocity,
            reduced_inv,
        })
    }

    fn solve(&self, r: &[f64; N]) -> [f64; N] {
        let ws = &self.w_speed;
        let pi = &self.pressure_inv;
        // Particular parts at zero speed and velocity.
        let pa0 = pi[0][0] * r[P_A] + pi[0][1] * r[P_B];
        let pb0 = pi[1][0] * r[P_A] + pi[1][1] * r[P_B];
        let angle0 = r[ANGLE] / self.w_angle;
        let height0 = r[Z] / self.w_z;
        let rhs_speed = r[SPEED] - ws[P_A] * pa0 - ws[P_B] * pb0 - ws[ANGLE] * angle0 - ws[Z] * height0;
        let rhs_velocity = r[VELOCITY] - self.w_velocity_angle * angle0 - self.w_velocity_z * height0;
        let ri = &self.reduced_inv;
        let speed = ri[0][0] * rhs_speed + ri[0][1] * rhs_velocity;
        let velocity = ri[1][0] * rhs_speed + ri[1][1] * rhs_velocity;
        let mut x = [0.0; N];
        x[P_A] = pa0 - self.pressure_per_speed[0] * speed;
        x[P_B] = pb0 - self.pressure_per_speed[1] * speed;
        x[ANGLE] = angle0 - self.angle_per_speed * speed;
        x[SPEED] = speed;
        x[Z] = height0 - self.height_per_velocity * velocity;
        x[VELOCITY] = velocity;
        x
    }
}
