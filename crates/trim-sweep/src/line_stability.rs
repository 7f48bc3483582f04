//! The stabilities of a grid line's real trims, evaluated together and looked up by each
//! trim's place among the line's roots.

use trim_solver::stability::{Stability, StabilityAnalyzer};
use trim_solver::Root;

/// The stabilities of one line's real trims, in grid and branch order, evaluated two by two
/// ([`StabilityAnalyzer::analyze_pair_into`]: the same results as one by one, faster).
#[derive(Default)]
pub(crate) struct LineStabilities {
    /// One per real trim of the line (grown to the longest line's count, then reused: their
    /// mode lists allocate once).
    slots: Vec<Stability>,
    /// Whether slot j holds a stability (its trim's evaluation succeeded).
    ok: Vec<bool>,
    /// Per root of the line, its slot (`u32::MAX` for a root that is no real trim): trims
    /// are found by their place among the line's roots, not by the order they are visited.
    slot_of: Vec<u32>,
}

impl LineStabilities {
    /// Evaluates every real trim among `roots` (the line's, point by point).
    pub(crate) fn analyze(&mut self, st: &mut StabilityAnalyzer, roots: &[Root]) {
        self.ok.clear();
        self.slot_of.clear();
        let mut next = 0u32;
        self.slot_of.extend(roots.iter().map(|r| {
            if r.is_real() {
                next += 1;
                next - 1
            } else {
                u32::MAX
            }
        }));
        let mut trims = roots.iter().filter(|r| r.is_real());
        let mut j = 0;
        while let Some(a) = trims.next() {
            let b = trims.next();
            let need = j + 1 + b.is_some() as usize;
            if self.slots.len() < need {
                self.slots.resize_with(need, Stability::default);
            }
            let (sa, rest) = self.slots[j..].split_first_mut().expect("a slot");
            match b {
                Some(b) => {
                    let [ra, rb] = st.analyze_pair_into([a, b], [sa, &mut rest[0]]);
                    self.ok.extend([ra.is_ok(), rb.is_ok()]);
                }
                None => self.ok.push(st.analyze_into(a, sa).is_ok()),
            }
            j = need;
        }
    }

    /// The stability of the line's root `i` (its index among the line's roots), if it is a
    /// real trim whose evaluation succeeded.
    pub(crate) fn of_root(&self, i: usize) -> Option<&Stability> {
        let j = *self.slot_of.get(i)? as usize;
        self.ok
            .get(j)
            .copied()
            .unwrap_or(false)
            .then(|| &self.slots[j])
    }
}
