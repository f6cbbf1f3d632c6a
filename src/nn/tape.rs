//! The tape: reverse-mode automatic differentiation.
//!
//! Every op evaluates its forward value at once, pushes the value as a new node and, when
//! any input needs a gradient, records a backward closure. [`Tape::backward`] seeds the
//! scalar loss with 1 and runs the closures in reverse order of recording (a valid reverse
//! topological order, since an op's inputs always exist before it). A closure *adds* into
//! its inputs' gradients, so a node used twice receives both contributions. Each gradient's
//! shape is asserted equal to its node's shape.
//!
//! Parameters are borrowed from a [`ParamStore`], never copied; when an op's backward has
//! run, the value and the gradient of its output are freed, which bounds the memory of
//! the backward pass by that of the forward.

use super::store::{ParamId, ParamStore};
use crate::tensor::{Tensor, Workspace};
use crate::{Error, Result};
use std::borrow::Cow;

/// A node of a [`Tape`]: the handle ops take and return. Cheap to copy; only meaningful
/// on the tape that made it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Var(usize);

/// The values of a tape's nodes, as a backward closure sees them.
pub struct Values<'t, 'a> {
    values: &'t [Cow<'a, Tensor>],
    output: usize,
}

impl Values<'_, '_> {
    /// The forward value of `var`.
    pub fn get(&self, var: Var) -> &Tensor {
        &self.values[var.0]
    }

    /// The forward value of the op's own output (what ReLU and sigmoid differentiate from).
    pub fn output(&self) -> &Tensor {
        &self.values[self.output]
    }
}

/// Gradient accumulator handed to backward closures.
pub struct GradSink<'t> {
    grads: &'t mut [Option<Tensor>],
    requires_grad: &'t [bool],
    shapes: &'t [Vec<usize>],
}

impl GradSink<'_> {
    /// Whether `var` wants a gradient (a parameter, a variable, or anything computed from one).
    pub fn needs(&self, var: Var) -> bool {
        self.requires_grad[var.0]
    }

    /// Adds `grad` into the gradient of `var` (moved in if it is the first contribution).
    /// Ignored if `var` needs no gradient.
    ///
    /// # Panics
    /// If the gradient's shape differs from the node's: an op's backward is wrong.
    pub fn add(&mut self, var: Var, grad: Tensor) {
        assert_eq!(
            grad.shape(),
            &self.shapes[var.0][..],
            "gradient shape of node {} differs from its value",
            var.0
        );
        if !self.requires_grad[var.0] {
            return;
        }
        match &mut self.grads[var.0] {
            Some(acc) => acc.data_mut().iter_mut().zip(grad.data()).for_each(|(a, g)| *a += g),
            slot @ None => *slot = Some(grad),
        }
    }
}

type BackwardFn<'a> = Box<dyn FnOnce(&Values<'_, 'a>, Tensor, &mut GradSink<'_>) -> Result<()> + 'a>;

struct Recorded<'a> {
    output: usize,
    backward: BackwardFn<'a>,
}

/// A recording of a forward computation, differentiable with [`Tape::backward`].
///
/// ```
/// use pileseg::nn::{ops, ParamStore, Tape};
/// use pileseg::tensor::Tensor;
/// let store = ParamStore::new();
/// let mut tape = Tape::new(&store);
/// let x = tape.variable(Tensor::from_vec(&[2], vec![1.0, -2.0])?);
/// let y = ops::mul(&mut tape, x, x)?; // x²
/// let loss = ops::sum(&mut tape, y)?;
/// let grads = tape.backward(loss)?;
/// assert_eq!(grads.of(x).unwrap().data(), &[2.0, -4.0]);
/// # Ok::<(), pileseg::Error>(())
/// ```
pub struct Tape<'a> {
    store: &'a ParamStore,
    values: Vec<Cow<'a, Tensor>>,
    shapes: Vec<Vec<usize>>,
    requires_grad: Vec<bool>,
    param_of: Vec<Option<ParamId>>,
    var_of_param: Vec<Option<Var>>,
    ops: Vec<Recorded<'a>>,
    workspace: Scratch<'a>,
}

/// The tape's convolution scratch: its own, or one the caller keeps across steps.
enum Scratch<'a> {
    Owned(Workspace),
    Borrowed(&'a mut Workspace),
}

impl<'a> Tape<'a> {
    /// An empty tape whose parameters come from `store`.
    pub fn new(store: &'a ParamStore) -> Self {
        Tape {
            store,
            values: Vec::new(),
            shapes: Vec::new(),
            requires_grad: Vec::new(),
            param_of: Vec::new(),
            var_of_param: vec![None; store.len()],
            ops: Vec::new(),
            workspace: Scratch::Owned(Workspace::new()),
        }
    }

    /// An empty tape whose convolutions use the caller's scratch `ws`, so that a training
    /// loop does not re-allocate (and page-fault) the im2col buffers at every step.
    pub fn with_workspace(store: &'a ParamStore, ws: &'a mut Workspace) -> Self {
        Tape { workspace: Scratch::Borrowed(ws), ..Tape::new(store) }
    }

    /// Takes the tape's convolution scratch (give it back with [`Tape::put_workspace`]),
    /// so that the forward kernels reuse one buffer across layers.
    pub fn take_workspace(&mut self) -> Workspace {
        match &mut self.workspace {
            Scratch::Owned(ws) => std::mem::take(ws),
            Scratch::Borrowed(ws) => std::mem::take(*ws),
        }
    }

    /// Returns the scratch taken by [`Tape::take_workspace`].
    pub fn put_workspace(&mut self, ws: Workspace) {
        match &mut self.workspace {
            Scratch::Owned(slot) => *slot = ws,
            Scratch::Borrowed(slot) => **slot = ws,
        }
    }

    fn push(&mut self, value: Cow<'a, Tensor>, requires_grad: bool, param: Option<ParamId>) -> Var {
        self.shapes.push(value.shape().to_vec());
        self.values.push(value);
        self.requires_grad.push(requires_grad);
        self.param_of.push(param);
        Var(self.values.len() - 1)
    }

    /// A constant input (data, targets): no gradient is computed for it.
    pub fn input(&mut self, value: Tensor) -> Var {
        self.push(Cow::Owned(value), false, None)
    }

    /// A constant input borrowed for the tape's lifetime (no copy).
    pub fn input_ref(&mut self, value: &'a Tensor) -> Var {
        self.push(Cow::Borrowed(value), false, None)
    }

    /// A leaf that wants its gradient ([`Gradients::of`]); for tests and input saliency.
    pub fn variable(&mut self, value: Tensor) -> Var {
        self.push(Cow::Owned(value), true, None)
    }

    /// The parameter `id` of the store, borrowed (not copied); the same `Var` each call.
    ///
    /// # Panics
    /// If `id` is not from this tape's store.
    pub fn param(&mut self, id: ParamId) -> Var {
        if let Some(var) = self.var_of_param[id.index()] {
            return var;
        }
        let var = self.push(Cow::Borrowed(self.store.get(id)), true, Some(id));
        self.var_of_param[id.index()] = Some(var);
        var
    }

    /// The forward value of `var`.
    pub fn value(&self, var: Var) -> &Tensor {
        &self.values[var.0]
    }

    /// Whether `var` needs a gradient.
    pub fn requires_grad(&self, var: Var) -> bool {
        self.requires_grad[var.0]
    }

    /// Number of nodes recorded so far.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether the tape holds no node.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Pushes the result of an op on `inputs`. `backward(values, grad_output, sink)` must
    /// add each input's gradient into `sink` (it owns `grad_output` and may reuse it); it is recorded only if some input needs a
    /// gradient. This is how every op in [`super::ops`] is written.
    pub fn record<F>(&mut self, inputs: &[Var], output: Tensor, backward: F) -> Var
    where
        F: FnOnce(&Values<'_, 'a>, Tensor, &mut GradSink<'_>) -> Result<()> + 'a,
    {
        let requires_grad = inputs.iter().any(|v| self.requires_grad[v.0]);
        let var = self.push(Cow::Owned(output), requires_grad, None);
        if requires_grad {
            self.ops.push(Recorded { output: var.0, backward: Box::new(backward) });
        }
        var
    }

    /// Runs the recorded backward closures from the scalar `loss` (seeded with 1) and
    /// returns the gradients of parameters and variables. Consumes the tape.
    pub fn backward(self, loss: Var) -> Result<Gradients> {
        if self.values[loss.0].len() != 1 {
            return Err(Error::shape(
                "backward",
                format!("loss must be a scalar, got {:?}", self.shapes[loss.0]),
            ));
        }
        let Tape { store, mut values, shapes, requires_grad, param_of, ops, .. } = self;
        let mut grads: Vec<Option<Tensor>> = vec![None; values.len()];
        if requires_grad[loss.0] {
            grads[loss.0] = Some(Tensor::full(&shapes[loss.0], 1.0));
        }
        for op in ops.into_iter().rev() {
            let Some(grad_output) = grads[op.output].take() else {
                continue; // not on a path to the loss
            };
            let mut sink = GradSink { grads: &mut grads, requires_grad: &requires_grad, shapes: &shapes };
            (op.backward)(&Values { values: &values, output: op.output }, grad_output, &mut sink)?;
            // Every consumer of this node ran before it: its value is no longer needed.
            values[op.output] = Cow::Owned(Tensor::zeros(&[0]));
        }
        let mut params = vec![None; store.len()];
        let mut vars = vec![None; grads.len()];
        for (i, g) in grads.into_iter().enumerate() {
            match param_of[i] {
                Some(id) => params[id.index()] = g,
                None => vars[i] = g,
            }
        }
        Ok(Gradients { params, vars })
    }
}

/// The gradients from one [`Tape::backward`]: by parameter and by variable.
#[derive(Clone, Debug)]
pub struct Gradients {
    params: Vec<Option<Tensor>>,
    vars: Vec<Option<Tensor>>,
}

impl Gradients {
    /// The gradient of parameter `id` (`None` if it did not reach the loss).
    pub fn param(&self, id: ParamId) -> Option<&Tensor> {
        self.params.get(id.index()).and_then(Option::as_ref)
    }

    /// The gradient of a leaf made by [`Tape::variable`].
    pub fn of(&self, var: Var) -> Option<&Tensor> {
        self.vars.get(var.0).and_then(Option::as_ref)
    }

    /// Parameter gradients, mutable (for clipping), indexed like the store.
    pub fn params_mut(&mut self) -> impl Iterator<Item = &mut Tensor> {
        self.params.iter_mut().flatten()
    }

    /// Parameter gradients, indexed like the store.
    pub fn params(&self) -> &[Option<Tensor>] {
        &self.params
    }
}
