//! Up to eight values on the stack: a point's roots, so that a solve allocates nothing.

use super::quadratics::C;

/// Up to eight values on the stack (a point's roots), so that a solve allocates nothing.
#[derive(Debug, Clone, Copy)]
pub(super) struct Stack8<T: Copy> {
    items: [T; 8],
    len: usize,
}

impl<T: Copy + Default> Stack8<T> {
    pub(super) fn new() -> Self {
        Self {
            items: [T::default(); 8],
            len: 0,
        }
    }

    /// Drops values beyond the eighth: no system here has more than eight roots.
    pub(super) fn push(&mut self, v: T) {
        if self.len < 8 {
            self.items[self.len] = v;
            self.len += 1;
        }
    }
}

impl<T: Copy> std::ops::Deref for Stack8<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.items[..self.len]
    }
}

impl<T: Copy> std::ops::DerefMut for Stack8<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.items[..self.len]
    }
}

impl<T: Copy + Default> FromIterator<T> for Stack8<T> {
    fn from_iter<I: IntoIterator<Item = T>>(iter: I) -> Self {
        let mut s = Self::new();
        for v in iter {
            s.push(v);
        }
        s
    }
}

pub(super) type Cands = Stack8<[C; 3]>;
