//! Parameter initialisation from an explicit seed.
//!
//! Kaiming/He uniform (He et al., 2015, for ReLU networks): `U(−b, b)` with
//! `b = √(6 / fan_in)`, so the variance is `2 / fan_in`.

use crate::tensor::Tensor;
use rand::rngs::StdRng;
use rand::Rng;

/// A tensor of `shape` drawn from Kaiming/He uniform with the given fan-in.
pub fn kaiming_uniform(rng: &mut StdRng, shape: &[usize], fan_in: usize) -> Tensor {
    let bound = (6.0 / fan_in.max(1) as f64).sqrt() as f32;
    let n: usize = shape.iter().product();
    let data = (0..n).map(|_| rng.random_range(-bound..bound)).collect();
    Tensor::from_vec(shape, data).expect("length matches shape")
}
