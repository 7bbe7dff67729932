//! The collapse queue: a binary min-heap of candidate edges with lazy deletion.
//!
//! Entries are never removed or updated in place. Each carries the version stamps of
//! its two endpoints at push time; an endpoint's version is bumped whenever its quadric,
//! position or neighbourhood changes, which makes older entries stale, and they are
//! discarded when popped. Ties in cost are broken by the (smaller, larger) endpoint
//! pair, so the pop order is a total order and the run is deterministic.
//! Implemented as a 4-ary implicit heap over 32-byte slots with one 128-bit key: the
//! cost mapped to an order-preserving `u64`, then the endpoint pair.

use std::cmp::Ordering;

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

/// Heap slot: one 128-bit key (the cost mapped to an order-preserving integer, then
/// the endpoint pair) plus the versions. Entries with equal keys are the same edge at
/// the same cost; at most one of them is current, so their relative order never
/// changes the outcome.
#[derive(Debug, Clone, Copy)]
struct Slot {
    key: u128,
    va: u32,
    vb: u32,
}

impl Slot {
    #[inline]
    fn new(e: Entry) -> Slot {
        // Order-preserving map of f64 onto u64 (costs are >= 0, but stay total).
        let bits = e.cost.to_bits();
        let c = if bits >> 63 == 1 {
            !bits
        } else {
            bits | (1 << 63)
        };
        Slot {
            key: ((c as u128) << 64) | ((e.a as u128) << 32) | e.b as u128,
            va: e.va,
            vb: e.vb,
        }
    }
    #[inline]
    fn less(&self, o: &Slot) -> bool {
        self.key < o.key
    }
    #[inline]
    fn entry(&self) -> Entry {
        let c = (self.key >> 64) as u64;
        let bits = if c >> 63 == 1 { c & !(1 << 63) } else { !c };
        Entry {
            cost: f64::from_bits(bits),
            a: (self.key >> 32) as u32,
            b: self.key as u32,
            va: self.va,
            vb: self.vb,
        }
    }
}

/// Arity of the heap: 4 children per node (shallower than binary, siblings share a
/// cache line pair).
const D: usize = 4;

/// Min-heap of [`Entry`] (a 4-ary implicit heap), ordered by cost, then by the
/// endpoint pair and the versions: a total order, so pops are deterministic.
#[derive(Debug, Default)]
pub struct Queue {
    heap: Vec<Slot>,
}

impl Queue {
    /// A queue built in O(n) from the given entries.
    pub fn from_vec(v: Vec<Entry>) -> Queue {
        Queue::build(v)
    }
    /// A queue built in O(n) from the given entries, without an intermediate vector.
    pub fn build(v: impl IntoIterator<Item = Entry>) -> Queue {
        let mut q = Queue {
            heap: v.into_iter().map(Slot::new).collect(),
        };
        let n = q.heap.len();
        if n > 1 {
            for i in (0..=(n - 2) / D).rev() {
                q.sift_down(i);
            }
        }
        q
    }
    /// Adds an entry.
    #[inline]
    pub fn push(&mut self, e: Entry) {
        self.heap.push(Slot::new(e));
        let mut i = self.heap.len() - 1;
        let s = self.heap[i];
        while i > 0 {
            let p = (i - 1) / D;
            if !s.less(&self.heap[p]) {
                break;
            }
            self.heap[i] = self.heap[p];
            i = p;
        }
        self.heap[i] = s;
    }
    /// The cheapest entry, if any.
    #[inline]
    pub fn peek(&self) -> Option<Entry> {
        self.heap.first().map(Slot::entry)
    }
    /// Removes and returns the cheapest entry.
    #[inline]
    pub fn pop(&mut self) -> Option<Entry> {
        let last = self.heap.pop()?;
        if self.heap.is_empty() {
            return Some(last.entry());
        }
        let top = std::mem::replace(&mut self.heap[0], last);
        self.sift_down(0);
        Some(top.entry())
    }
    #[inline]
    fn sift_down(&mut self, mut i: usize) {
        let n = self.heap.len();
        let s = self.heap[i];
        loop {
            let c0 = D * i + 1;
            if c0 >= n {
                break;
            }
            let mut best = c0;
            for c in c0 + 1..(c0 + D).min(n) {
                if self.heap[c].less(&self.heap[best]) {
                    best = c;
                }
            }
            if !self.heap[best].less(&s) {
                break;
            }
            self.heap[i] = self.heap[best];
            i = best;
        }
        self.heap[i] = s;
    }
    /// Drops the entries `keep` rejects and restores the heap in O(n). Pop order is a
    /// total order, so this never changes what is popped.
    pub fn retain(&mut self, mut keep: impl FnMut(&Entry) -> bool) {
        self.heap.retain(|s| keep(&s.entry()));
        let n = self.heap.len();
        if n > 1 {
            for i in (0..=(n - 2) / D).rev() {
                self.sift_down(i);
            }
        }
        self.heap.shrink_to(n + n / 2);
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

impl PartialEq for Entry {
    fn eq(&self, o: &Self) -> bool {
        self.cost.total_cmp(&o.cost) == Ordering::Equal
            && (self.a, self.b, self.va, self.vb) == (o.a, o.b, o.va, o.vb)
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

    #[test]
    fn agrees_with_sorting_on_many_entries() {
        let mut x = 12345u64;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut all = Vec::new();
        let mut q = Queue::default();
        for i in 0..2000u32 {
            let e = Entry {
                cost: (rnd() % 50) as f64 * 0.25,
                a: i % 7,
                b: (rnd() % 1000) as u32,
                va: i,
                vb: 0,
            };
            all.push(e);
            if i % 3 == 0 {
                q.push(e);
            }
        }
        let mut q2 = Queue::from_vec(all.iter().copied().filter(|e| e.va % 3 != 0).collect());
        while let Some(e) = q.pop() {
            q2.push(e);
        }
        let key = |p: &Entry| (p.cost.to_bits(), p.a, p.b);
        all.sort_by_key(key);
        let got: Vec<Entry> = std::iter::from_fn(|| q2.pop()).collect();
        assert_eq!(
            got.iter().map(key).collect::<Vec<_>>(),
            all.iter().map(key).collect::<Vec<_>>()
        );
        let mut g = got.clone();
        g.sort_by_key(|p| (key(p), p.va));
        all.sort_by_key(|p| (key(p), p.va));
        assert_eq!(g, all);
    }
}
