//! The sensor: radiance → electrons with shot noise, read noise, 8-bit quantization.

use super::settings::RenderSettings;
use rand::rngs::StdRng;
use rand::Rng;

/// Two independent standard normal draws from one 64-bit random word (Box–Muller with
/// two 24-bit uniforms).
#[inline]
fn standard_normal_pair(rng: &mut StdRng) -> (f32, f32) {
    let bits = rng.random::<u64>();
    let unit = |b: u64| (b >> 40) as f32 * (1.0 / (1u64 << 24) as f32);
    let u1 = unit(bits).max(f32::MIN_POSITIVE);
    let u2 = unit(bits << 32);
    let radius = (-2.0 * u1.ln()).sqrt();
    let (sin, cos) = (std::f32::consts::TAU * u2).sin_cos();
    (radius * cos, radius * sin)
}

/// The 8-bit value read for `radiance` (1 = full scale at exposure 1): exposure, shot
/// noise (Gaussian approximation of Poisson with variance = mean electrons), read noise
/// in digital numbers, rounding and clamping to 0..=255.
#[inline]
pub fn read_pixel(radiance: f32, settings: &RenderSettings, rng: &mut StdRng) -> u8 {
    let mut dn = radiance * settings.exposure * 255.0;
    if settings.full_well_electrons > 0.0 || settings.read_noise_dn > 0.0 {
        let (shot_z, read_z) = standard_normal_pair(rng);
        if settings.full_well_electrons > 0.0 {
            let electrons = (radiance * settings.exposure).clamp(0.0, 1.0) * settings.full_well_electrons;
            dn += electrons.sqrt() * shot_z * 255.0 / settings.full_well_electrons;
        }
        dn += settings.read_noise_dn * read_z;
    }
    dn.round().clamp(0.0, 255.0) as u8
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn noise_statistics_match_the_model() {
        let mut rng = StdRng::seed_from_u64(5);
        let clean = RenderSettings::default().noiseless();
        assert_eq!(read_pixel(0.5, &clean, &mut rng), 128);
        assert_eq!(read_pixel(3.0, &clean, &mut rng), 255);
        assert_eq!(read_pixel(-1.0, &clean, &mut rng), 0);
        // Shot noise only: variance in DN = mean electrons × (255 / full well)².
        let s = RenderSettings { read_noise_dn: 0.0, full_well_electrons: 400.0, ..clean };
        let n = 20_000;
        let v: Vec<f32> = (0..n).map(|_| f32::from(read_pixel(0.25, &s, &mut rng))).collect();
        let mean = v.iter().sum::<f32>() / n as f32;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / n as f32;
        let expected = 100.0 * (255.0f32 / 400.0).powi(2) + 1.0 / 12.0;
        assert!((mean - 63.75).abs() < 0.2, "{mean}");
        assert!((var / expected - 1.0).abs() < 0.1, "{var} vs {expected}");
        // Both noises: variances add (the two draws are independent).
        let both = RenderSettings { read_noise_dn: 2.0, ..s };
        let v: Vec<f32> = (0..n).map(|_| f32::from(read_pixel(0.25, &both, &mut rng))).collect();
        let mean = v.iter().sum::<f32>() / n as f32;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / n as f32;
        assert!((var / (expected + 4.0) - 1.0).abs() < 0.1, "{var} vs {}", expected + 4.0);
    }
}
