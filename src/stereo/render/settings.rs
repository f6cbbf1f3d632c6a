//! [`RenderSettings`]: the knobs of the IR renderer and the sensor model.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Lighting, sampling and sensor parameters. Radiance units: a Lambertian surface of
/// albedo 1 under irradiance 1 reads full scale (255) at exposure 1 before noise.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RenderSettings {
    /// Uniform ambient irradiance (no shadows from it).
    pub ambient: f32,
    /// Exposure: multiplies the radiance before the sensor.
    pub exposure: f32,
    /// Samples per pixel (≥ 1), stratified over the pixel; 1 = the pixel centre.
    pub samples_per_pixel: u32,
    /// Electrons at full scale (the sensor's full well): sets the shot noise, Poisson in
    /// electrons; 0 = no shot noise.
    pub full_well_electrons: f32,
    /// Read noise, standard deviation in 8-bit digital numbers; 0 = none.
    pub read_noise_dn: f32,
    /// Whether the projector casts shadows (shadow rays); off, every lit-facing point sees it.
    pub shadows: bool,
    /// Seed of the sensor noise and the sample jitter.
    pub seed: u64,
}

impl Default for RenderSettings {
    /// Ambient 0.1, exposure 1, 1 sample per pixel, 4,000 e⁻ full well, 1 DN read noise,
    /// shadows on, seed 0.
    fn default() -> Self {
        RenderSettings {
            ambient: 0.1,
            exposure: 1.0,
            samples_per_pixel: 1,
            full_well_electrons: 4000.0,
            read_noise_dn: 1.0,
            shadows: true,
            seed: 0,
        }
    }
}

impl RenderSettings {
    /// The same settings without any noise (for tests with exact answers).
    pub fn noiseless(self) -> Self {
        RenderSettings { full_well_electrons: 0.0, read_noise_dn: 0.0, ..self }
    }

    /// Errors for negative or non-finite values, or zero samples per pixel.
    pub fn validate(&self) -> Result<()> {
        for (what, v) in [
            ("ambient", self.ambient),
            ("exposure", self.exposure),
            ("full well", self.full_well_electrons),
            ("read noise", self.read_noise_dn),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(format!("render {what}"), format!("{v} must be finite and >= 0")));
            }
        }
        if self.samples_per_pixel == 0 || self.samples_per_pixel > 1024 {
            return Err(Error::invalid(
                "samples per pixel",
                format!("{} is not in 1..=1024", self.samples_per_pixel),
            ));
        }
        Ok(())
    }
}
