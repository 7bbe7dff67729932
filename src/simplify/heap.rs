//! The collapse queue: a binary min-heap of candidate edges with lazy deletion.
//!
//! Entries are never removed or updated in place. Each carries the version stamps of
//! its two endpoints at push time; an endpoint's version is bumped whenever its quadric,
//! position or neighbourhood changes, which makes older entries stale, and they are
//! discarded when popped. Ties in cost are broken by the (smaller, larger) endpoint
//! pair, so the pop order is a total order and the run is deterministic.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// One candidate collapse of edge `(a, b)`, `a < b`.
#[derive(Debug, Clone, Copy)]
pub struct Entry {
    /// Quadric cost of the collapse.
    pub cost: f64,
    /// Smaller endpoint.
    pub a: u32,
    /// Larger endpoint.
    pub b: u32,
    /// Version of `a` at push time.
    pub va: u32,
    /// Version of `b` at push time.
    pub vb: u32,
}

impl PartialEq for Entry {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    /// Reversed, so that `BinaryHeap` (a max-heap) pops the cheapest entry first.
    fn cmp(&self, o: &Self) -> Ordering {
        o.cost
            .total_cmp(&self.cost)
            .then(o.a.cmp(&self.a))
            .then(o.b.cmp(&self.b))
            .then(o.va.cmp(&self.va))
            .then(o.vb.cmp(&self.vb))
    }
}

/// Min-heap of [`Entry`].
#[derive(Debug, Default)]
pub struct Queue {
    heap: BinaryHeap<Entry>,
}

impl Queue {
    /// A queue built in O(n) from the given entries.
    pub fn from_vec(v: Vec<Entry>) -> Queue {
        Queue {
            heap: BinaryHeap::from(v),
        }
    }
    /// Adds an entry.
    #[inline]
    pub fn push(&mut self, e: Entry) {
        self.heap.push(e);
    }
    /// The cheapest entry, if any.
    #[inline]
    pub fn peek(&self) -> Option<&Entry> {
        self.heap.peek()
    }
    /// Removes and returns the cheapest entry.
    #[inline]
    pub fn pop(&mut self) -> Option<Entry> {
        self.heap.pop()
    }
    /// Number of entries, stale ones included.
    pub fn len(&self) -> usize {
        self.heap.len()
    }
    /// Whether no entry is left.
    pub fn is_empty(&self) -> bool {
        self.heap.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_cheapest_first_and_breaks_ties_by_edge() {
        let e = |cost, a, b| Entry {
            cost,
            a,
            b,
            va: 0,
            vb: 0,
        };
        let mut q = Queue::from_vec(vec![e(2.0, 0, 1), e(1.0, 5, 6), e(1.0, 2, 9), e(0.5, 7, 8)]);
        let order: Vec<(u32, u32)> = std::iter::from_fn(|| q.pop()).map(|e| (e.a, e.b)).collect();
        assert_eq!(order, vec![(7, 8), (2, 9), (5, 6), (0, 1)]);
    }
}
