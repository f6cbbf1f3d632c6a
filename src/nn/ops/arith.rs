//! Element-wise arithmetic and reductions: `add` (the residual connection), `mul`,
//! `scale`, `sum`, `mean`, `dot_const`.

use crate::nn::tape::{Tape, Var};
use crate::tensor::Tensor;
use crate::{Error, Result};

fn same_shape(op: &'static str, tape: &Tape<'_>, a: Var, b: Var) -> Result<()> {
    let (sa, sb) = (tape.value(a).shape(), tape.value(b).shape());
    if sa != sb {
        return Err(Error::shape(op, format!("{sa:?} vs {sb:?}")));
    }
    Ok(())
}

/// `a + b`, same shapes (a residual connection). ∂/∂a = ∂/∂b = upstream.
pub fn add(tape: &mut Tape<'_>, a: Var, b: Var) -> Result<Var> {
    same_shape("add", tape, a, b)?;
    let out = tape.value(a).zip_map(tape.value(b), |x, y| x + y);
    Ok(tape.record(&[a, b], out, move |_, g, sink| {
        if sink.needs(a) {
            sink.add(a, g.clone());
        }
        sink.add(b, g);
        Ok(())
    }))
}

/// `a ⊙ b`, same shapes. ∂/∂a = upstream ⊙ b, ∂/∂b = upstream ⊙ a.
pub fn mul(tape: &mut Tape<'_>, a: Var, b: Var) -> Result<Var> {
    same_shape("mul", tape, a, b)?;
    let out = tape.value(a).zip_map(tape.value(b), |x, y| x * y);
    Ok(tape.record(&[a, b], out, move |v, g, sink| {
        if sink.needs(a) {
            sink.add(a, g.zip_map(v.get(b), |g, y| g * y));
        }
        if sink.needs(b) {
            sink.add(b, g.zip_map(v.get(a), |g, x| g * x));
        }
        Ok(())
    }))
}

/// `s · a`. ∂/∂a = s · upstream.
pub fn scale(tape: &mut Tape<'_>, a: Var, s: f32) -> Result<Var> {
    let x = tape.value(a);
    let out = Tensor::from_vec(x.shape(), x.data().iter().map(|v| v * s).collect())?;
    Ok(tape.record(&[a], out, move |_, mut g, sink| {
        g.data_mut().iter_mut().for_each(|v| *v *= s);
        sink.add(a, g);
        Ok(())
    }))
}

/// `Σ c ⊙ a` with a constant `c` of `a`'s shape: a scalar. ∂/∂a = upstream · c. With a
/// random `c` it is the non-trivial upstream gradient of the gradient checks.
pub fn dot_const(tape: &mut Tape<'_>, a: Var, c: &Tensor) -> Result<Var> {
    let x = tape.value(a);
    if x.shape() != c.shape() {
        return Err(Error::shape("dot_const", format!("{:?} vs {:?}", x.shape(), c.shape())));
    }
    let total: f64 = x.data().iter().zip(c.data()).map(|(&x, &c)| x as f64 * c as f64).sum();
    let c = c.clone();
    Ok(tape.record(&[a], Tensor::scalar(total as f32), move |_, g, sink| {
        let g = g.data()[0];
        sink.add(a, Tensor::from_vec(c.shape(), c.data().iter().map(|v| v * g).collect())?);
        Ok(())
    }))
}

/// `Σ a`: a scalar. ∂/∂a = upstream everywhere.
pub fn sum(tape: &mut Tape<'_>, a: Var) -> Result<Var> {
    let x = tape.value(a);
    let (shape, total) = (x.shape().to_vec(), x.data().iter().map(|&v| v as f64).sum::<f64>());
    Ok(tape.record(&[a], Tensor::scalar(total as f32), move |_, g, sink| {
        sink.add(a, Tensor::full(&shape, g.data()[0]));
        Ok(())
    }))
}

/// `Σ a / n`: a scalar. ∂/∂a = upstream / n everywhere.
pub fn mean(tape: &mut Tape<'_>, a: Var) -> Result<Var> {
    let n = tape.value(a).len();
    if n == 0 {
        return Err(Error::shape("mean", "empty tensor"));
    }
    let total = sum(tape, a)?;
    scale(tape, total, 1.0 / n as f32)
}
