//! The sensor: radiance → electrons with shot noise, read noise, 8-bit quantization.

use super::settings::RenderSettings;
use rand::rngs::StdRng;
use rand::Rng;

/// A standard normal draw (Box–Muller).
#[inline]
fn standard_normal(rng: &mut StdRng) -> f32 {
    let u1 = rng.random::<f32>().max(f32::MIN_POSITIVE);
    let u2 = rng.random::<f32>();
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}

/// The 8-bit value read for `radiance` (1 = full scale at exposure 1): exposure, shot
/// noise (Gaussian approximation of Poisson with variance = mean electrons), read noise
/// in digital numbers, rounding and clamping to 0..=255.
#[inline]
pub fn read_pixel(radiance: f32, settings: &RenderSettings, rng: &mut StdRng) -> u8 {
    let mut dn = radiance * settings.exposure * 255.0;
    if settings.full_well_electrons > 0.0 {
        let electrons = (radiance * settings.exposure).clamp(0.0, 1.0) * settings.full_well_electrons;
        let shot = electrons.sqrt() * standard_normal(rng);
        dn += shot * 255.0 / settings.full_well_electrons;
    }
    if settings.read_noise_dn > 0.0 {
        dn += settings.read_noise_dn * standard_normal(rng);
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
    }
}
