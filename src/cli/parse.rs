//! Value parsers shared by the subcommands, so that a value out of its range is a usage
//! error (exit 2, clap's message naming the flag) before anything runs.

/// A number in `[lo, hi]` (`open_lo`: `lo` itself excluded), finite.
fn ranged<T>(s: &str, lo: T, hi: T, open_lo: bool) -> Result<T, String>
where
    T: std::str::FromStr + PartialOrd + Copy + std::fmt::Display,
    T::Err: std::fmt::Display,
{
    let v: T = s.trim().parse().map_err(|e| format!("`{s}`: {e}"))?;
    let above = if open_lo { v > lo } else { v >= lo };
    if above && v <= hi {
        Ok(v)
    } else {
        let open = if open_lo { "(" } else { "[" };
        Err(format!("{v} is not in {open}{lo}, {hi}]"))
    }
}

/// A probability threshold in (0, 1).
pub fn threshold(s: &str) -> Result<f32, String> {
    let t: f32 = ranged(s, 0.0, 1.0, true)?;
    if t < 1.0 {
        Ok(t)
    } else {
        Err(format!("{t} is not in (0, 1)"))
    }
}

/// A zoom-in factor in [1, MAX_ZOOM_IN].
pub fn zoom_in(s: &str) -> Result<f64, String> {
    ranged(s, 1.0, pileseg::model::MAX_ZOOM_IN, false)
}

/// A fraction in [0, 1].
pub fn fraction(s: &str) -> Result<f64, String> {
    ranged(s, 0.0, 1.0, false)
}

/// A target IoU in (0, 1].
pub fn iou(s: &str) -> Result<f64, String> {
    ranged(s, 0.0, 1.0, true)
}

/// A matching distance as a fraction of the image diagonal, in (0, 0.1].
pub fn max_dist(s: &str) -> Result<f64, String> {
    ranged(s, 0.0, 0.1, true)
}

/// A learning rate, finite and in (0, 1].
pub fn learning_rate(s: &str) -> Result<f32, String> {
    ranged(s, 0.0, 1.0, true)
}

/// A loss weight or a millimetre size: finite, in [0, 1000].
pub fn weight(s: &str) -> Result<f32, String> {
    ranged(s, 0.0, 1000.0, false)
}

/// Test-time views: 1, 2 or 4.
pub fn views(s: &str) -> Result<usize, String> {
    match s.trim() {
        "1" | "2" | "4" => Ok(s.trim().parse().expect("a digit")),
        _ => Err(format!("`{s}`: use 1, 2 or 4")),
    }
}

/// A shard `I/N` with `I < N`, checked here so a bad one is a usage error.
pub fn shard(s: &str) -> Result<String, String> {
    s.parse::<pileseg::data::Shard>().map(|_| s.to_string()).map_err(|e| e.to_string())
}

/// A click jitter radius in pixels, in [0, 100].
pub fn jitter(s: &str) -> Result<f64, String> {
    ranged(s, 0.0, 100.0, false)
}

/// A count in `[lo, hi]`.
fn count(s: &str, lo: usize, hi: usize) -> Result<usize, String> {
    ranged(s, lo, hi, false)
}

/// Worker threads: 0 (one per core) to [`pileseg::parallel::MAX_THREADS`].
pub fn threads(s: &str) -> Result<usize, String> {
    count(s, 0, pileseg::parallel::MAX_THREADS)
}

/// An image side for the generator, in [16, [`pileseg::data::MAX_IMAGE_SIDE`]] pixels.
pub fn image_side(s: &str) -> Result<usize, String> {
    count(s, 16, pileseg::data::MAX_IMAGE_SIDE)
}

/// Objects per scene, in [1, [`pileseg::data::MAX_OBJECTS`]].
pub fn objects(s: &str) -> Result<usize, String> {
    count(s, 1, pileseg::data::MAX_OBJECTS)
}

/// Epochs in total, in [1, 100000].
pub fn epochs(s: &str) -> Result<usize, String> {
    count(s, 1, 100_000)
}

/// Samples per training step, in [1, 1024].
pub fn batch(s: &str) -> Result<usize, String> {
    count(s, 1, 1024)
}

/// Clicks per instance per epoch, in [1, 1000].
pub fn seeds_per_instance(s: &str) -> Result<usize, String> {
    count(s, 1, 1000)
}

/// A step interval, in [1, 10⁹].
pub fn steps(s: &str) -> Result<usize, String> {
    count(s, 1, 1_000_000_000)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_enforced() {
        assert_eq!(threshold("0.8"), Ok(0.8));
        assert!(threshold("1").is_err() && threshold("0").is_err() && threshold("nan").is_err());
        assert!(fraction("1").is_ok() && fraction("-0.1").is_err() && fraction("inf").is_err());
        assert!(max_dist("0.0075").is_ok() && max_dist("0.5").is_err());
        assert!(learning_rate("-1").is_err() && learning_rate("1e-3").is_ok());
        assert!(views("3").is_err() && views("4").is_ok());
        assert!(shard("3/2").is_err() && shard("1/2").is_ok());
    }
}
