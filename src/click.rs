//! [`Click`]: one operator click on an image, positive (on the object wanted) or negative
//! (on something that is not part of it). Shared by inference ([`crate::model`]) and the
//! click-simulation protocols of [`crate::eval`].

use serde::{Deserialize, Serialize};

/// A click at pixel `(x, y)` of the input image (column, row; `(0, 0)` is the top-left
/// pixel).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Click {
    /// Column, pixels.
    pub x: usize,
    /// Row, pixels.
    pub y: usize,
    /// `true` on the object wanted, `false` on a pixel that must not be in its mask.
    pub positive: bool,
}

impl Click {
    /// A positive click at `(x, y)`.
    pub fn positive(x: usize, y: usize) -> Click {
        Click { x, y, positive: true }
    }

    /// A negative click at `(x, y)`.
    pub fn negative(x: usize, y: usize) -> Click {
        Click { x, y, positive: false }
    }

    /// The pixel clicked.
    ///
    /// ```
    /// use pileseg::Click;
    /// assert_eq!(Click::from((3, 4)), Click::positive(3, 4));
    /// assert_eq!(Click::negative(3, 4).pixel(), (3, 4));
    /// ```
    pub fn pixel(self) -> (usize, usize) {
        (self.x, self.y)
    }
}

/// A pixel `(x, y)` as a positive click (what the one-click calls take).
impl From<(usize, usize)> for Click {
    fn from((x, y): (usize, usize)) -> Click {
        Click::positive(x, y)
    }
}
