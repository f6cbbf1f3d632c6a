//! [`SimParams`]: every knob of the simulation in one place.

use crate::geom::Vec3;
use crate::{Error, Result};

/// Simulation parameters (SI units). The defaults are the ones the drop scenario and the
/// benchmarks use: a fixed step of 1/240 s (collision once per step) with two solver
/// substeps of 1/480 s, 4 biased and 2 relaxing iterations each, 120 Hz contacts.
#[derive(Clone, Debug, PartialEq)]
pub struct SimParams {
    /// Gravity (m/s²).
    pub gravity: Vec3,
    /// Fixed time step (s).
    pub dt: f64,
    /// Solver substeps per step (collision runs once per step).
    pub substeps: usize,
    /// Velocity iterations with position bias, per substep.
    pub iterations: usize,
    /// Relaxation iterations without bias, per substep (remove the bias velocity).
    pub relax_iterations: usize,
    /// Contact stiffness as a frequency (Hz); the soft-step spring.
    pub contact_hertz: f64,
    /// Contact damping ratio (dimensionless).
    pub contact_damping_ratio: f64,
    /// Largest velocity position correction may push bodies apart with (m/s).
    pub max_push_velocity: f64,
    /// Contacts are kept up to this separation (m), plus the distance bodies cover in a step.
    pub contact_margin: f64,
    /// Penetration left uncorrected (m).
    pub allowed_penetration: f64,
    /// Relative normal speed below which restitution is ignored (m/s).
    pub restitution_threshold: f64,
    /// Warm-started impulses are matched to new contact points within this distance (m).
    pub match_distance: f64,
    /// Rolling resistance as a lever arm (m): contacts resist relative rotation with a
    /// torque up to this times the normal force (0 = none, ideal rolling).
    pub rolling_resistance: f64,
    /// Linear velocity damping (1/s).
    pub linear_damping: f64,
    /// Angular velocity damping (1/s).
    pub angular_damping: f64,
    /// Whether islands of bodies may fall asleep.
    pub sleeping: bool,
    /// A body counts as still below this linear speed (m/s)…
    pub sleep_linear_speed: f64,
    /// …and this angular speed (rad/s)…
    pub sleep_angular_speed: f64,
    /// …and its island sleeps when all its bodies have been still this long (s).
    pub time_to_sleep: f64,
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams {
            gravity: Vec3::new(0.0, 0.0, -9.81),
            dt: 1.0 / 240.0,
            substeps: 2,
            iterations: 4,
            relax_iterations: 2,
            contact_hertz: 120.0,
            contact_damping_ratio: 10.0,
            max_push_velocity: 0.5,
            contact_margin: 0.002,
            allowed_penetration: 0.0,
            restitution_threshold: 0.3,
            match_distance: 0.002,
            rolling_resistance: 0.0,
            linear_damping: 0.0,
            angular_damping: 0.0,
            sleeping: true,
            sleep_linear_speed: 0.005,
            sleep_angular_speed: 0.05,
            time_to_sleep: 0.25,
        }
    }
}

impl SimParams {
    /// Checks every value is in its domain.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("dt", self.dt),
            ("contact_hertz", self.contact_hertz),
            ("contact_damping_ratio", self.contact_damping_ratio),
            ("max_push_velocity", self.max_push_velocity),
            ("contact_margin", self.contact_margin),
            ("match_distance", self.match_distance),
        ];
        for (what, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(
                    format!("SimParams.{what}"),
                    format!("must be finite and > 0, got {v}"),
                ));
            }
        }
        let non_negative = [
            ("allowed_penetration", self.allowed_penetration),
            ("restitution_threshold", self.restitution_threshold),
            ("rolling_resistance", self.rolling_resistance),
            ("linear_damping", self.linear_damping),
            ("angular_damping", self.angular_damping),
            ("sleep_linear_speed", self.sleep_linear_speed),
            ("sleep_angular_speed", self.sleep_angular_speed),
            ("time_to_sleep", self.time_to_sleep),
        ];
        for (what, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    format!("SimParams.{what}"),
                    format!("must be finite and >= 0, got {v}"),
                ));
            }
        }
        if self.substeps == 0 || self.iterations == 0 {
            return Err(Error::invalid("SimParams", "substeps and iterations must be at least 1"));
        }
        if !self.gravity.is_finite() {
            return Err(Error::invalid("SimParams.gravity", "must be finite"));
        }
        Ok(())
    }
}
