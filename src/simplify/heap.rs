//! The collapse queue: a 4-ary min-heap of candidate edges with lazy re-evaluation.
//!
//! Reference: the "lazy" priority-queue update of greedy simplifiers — entries are not
//! re-keyed when a neighbouring collapse changes their cost; the edge is re-planned when
//! its entry reaches the top, and pushed back if its cost has grown (QSlim re-keys
//! eagerly instead, through a heap slot per edge).
//!
//! Why it is exact: a collapse only ever adds a quadric to its survivor, and the cost of
//! an edge is the minimum of a sum of positive semi-definite quadrics, so costs never
//! decrease. A stale entry's key is therefore a lower bound of its edge's true cost, and
//! a top entry whose cost is still the edge's cost is the cheapest collapse there is.
//! The engine re-plans every top entry (it needs the placement anyway) and pushes it
//! back when its cost changed and it is no longer the cheapest. Entries of removed
//! vertices are skipped when they surface, or dropped all at once by
//! [`Queue::retain`] when they have piled up.
//!
//! Keys are one 128-bit integer `(cost, smaller endpoint, larger endpoint)`: the cost
//! mapped to an order-preserving `u64`, then the pair; a slot is 16 bytes, four children
//! share a cache line. The order is total up to identical entries for one edge, which
//! pop one right after the other, so runs are deterministic.

/// One candidate collapse of edge `(a, b)`, `a < b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    /// Quadric cost of the collapse when it was planned.
    pub cost: f64,
    /// Smaller endpoint.
    pub a: u32,
    /// Larger endpoint.
    pub b: u32,
}

/// Order-preserving map of `f64` onto `u64` (total, also for negative values).
#[inline]
fn cost_key(cost: f64) -> u64 {
    let bits = cost.to_bits();
    if bits >> 63 == 1 {
        !bits
    } else {
        bits | (1 << 63)
    }
}

#[inline]
fn cost_of(c: u64) -> f64 {
    f64::from_bits(if c >> 63 == 1 { c & !(1 << 63) } else { !c })
}

#[inline]
fn key_of(e: &Entry) -> u128 {
    ((cost_key(e.cost) as u128) << 64) | ((e.a as u128) << 32) | e.b as u128
}

#[inline]
fn entry_of(k: u128) -> Entry {
    Entry {
        cost: cost_of((k >> 64) as u64),
        a: (k >> 32) as u32,
        b: k as u32,
    }
}

/// Whether entries `x` and `y` order equally (same cost and edge).
#[inline]
pub fn same_key(x: &Entry, y: &Entry) -> bool {
    key_of(x) == key_of(y)
}

/// Whether `x` orders no later than `y`.
#[inline]
pub fn not_after(x: &Entry, y: &Entry) -> bool {
    key_of(x) <= key_of(y)
}

/// Arity of the heap: 4 children per node (shallower than binary; `min_child` is
/// written for four).
const D: usize = 4;

/// Slots before the root, so that the four children of a node fill one cache line.
const PAD: usize = D - 1;

/// Never a key: `a < b` in every entry, so the low 64 bits are never all ones. Fills
/// the unused slots, so the smallest of a node's children needs no bounds test.
const EMPTY: u128 = u128::MAX;

/// Four keys in one 64-byte cache line.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct Line([u128; D]);

/// Min-heap of [`Entry`] ordered by cost, then by the endpoint pair.
///
/// Layout: node `i` lives in slot `i + PAD` of an array of 64-byte lines, so the
/// children `D·i + 1 ..= D·i + D` of node `i` are exactly line `i + 1`: every level a
/// pop walks down touches one cache line. Slots past the last entry hold a never-key.
#[derive(Debug, Default)]
pub struct Queue {
    lines: Vec<Line>,
    len: usize,
}

impl Queue {
    /// A queue built in O(n) from the given entries.
    pub fn build(v: impl IntoIterator<Item = Entry>) -> Queue {
        let mut q = Queue::default();
        for e in v {
            q.put(q.len, key_of(&e));
            q.len += 1;
        }
        let n = q.len;
        if n > 1 {
            for i in (0..=(n - 2) / D).rev() {
                q.sift_down(i);
            }
        }
        q
    }

    #[inline]
    fn get(&self, i: usize) -> u128 {
        let s = i + PAD;
        self.lines[s / D].0[s % D]
    }

    /// Writes slot `i`, growing the array by a line of [`EMPTY`] when needed.
    #[inline]
    fn put(&mut self, i: usize, k: u128) {
        let s = i + PAD;
        if s / D == self.lines.len() {
            self.lines.push(Line([EMPTY; D]));
        }
        self.set(i, k);
    }

    /// Writes slot `i`, which exists.
    #[inline]
    fn set(&mut self, i: usize, k: u128) {
        let s = i + PAD;
        self.lines[s / D].0[s % D] = k;
    }

    #[inline]
    fn sift_up(&mut self, mut i: usize) {
        let s = self.get(i);
        while i > 0 {
            let p = (i - 1) / D;
            let kp = self.get(p);
            if s >= kp {
                break;
            }
            self.set(i, kp);
            i = p;
        }
        self.set(i, s);
    }

    /// The smallest child of node `i` and its key, if it has children.
    #[inline]
    fn min_child(&self, i: usize) -> Option<(usize, u128)> {
        if D * i + 1 >= self.len {
            return None;
        }
        // A tournament: two independent comparisons, then one (a shorter dependency
        // chain than a scan before the next level's address is known).
        let c = &self.lines[i + 1].0;
        let (b01, k01) = if c[1] < c[0] { (1, c[1]) } else { (0, c[0]) };
        let (b23, k23) = if c[3] < c[2] { (3, c[3]) } else { (2, c[2]) };
        let (best, k) = if k23 < k01 { (b23, k23) } else { (b01, k01) };
        Some((D * i + 1 + best, k))
    }

    #[inline]
    fn sift_down(&mut self, mut i: usize) {
        let s = self.get(i);
        while let Some((best, k)) = self.min_child(i) {
            if k >= s {
                break;
            }
            self.set(i, k);
            i = best;
        }
        self.set(i, s);
    }

    /// Adds an entry.
    #[inline]
    pub fn push(&mut self, e: Entry) {
        let i = self.len;
        self.put(i, key_of(&e));
        self.len += 1;
        self.sift_up(i);
    }

    /// The cheapest entry, if any.
    #[inline]
    pub fn peek(&self) -> Option<Entry> {
        (self.len > 0).then(|| entry_of(self.get(0)))
    }

    /// The entry that would be the cheapest without the top one, if any.
    #[inline]
    pub fn peek_second(&self) -> Option<Entry> {
        self.min_child(0).map(|(_, k)| entry_of(k))
    }

    /// Replaces the cheapest entry by `e`: a pop followed by a push, in one sift down
    /// from the root. Does nothing on an empty queue.
    pub fn replace_top(&mut self, e: Entry) {
        if self.len > 0 {
            self.set(0, key_of(&e));
            self.sift_down(0);
        }
    }

    /// Removes and returns the cheapest entry. Bottom-up (Floyd): the hole at the root
    /// walks down along the smaller children to a leaf, and the last slot is sifted up
    /// from there — fewer comparisons than sifting the last slot down from the root,
    /// since it usually belongs near the bottom.
    pub fn pop(&mut self) -> Option<Entry> {
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        let last = self.get(self.len);
        self.set(self.len, EMPTY);
        if self.len == 0 {
            return Some(entry_of(last));
        }
        let top = self.get(0);
        let mut i = 0;
        while let Some((best, k)) = self.min_child(i) {
            self.set(i, k);
            i = best;
        }
        self.set(i, last);
        self.sift_up(i);
        Some(entry_of(top))
    }

    /// Drops every entry `keep` refuses and restores the heap in O(n). The entries
    /// left pop in the same order as before: the order is one of keys alone.
    pub fn retain(&mut self, mut keep: impl FnMut(&Entry) -> bool) {
        let mut n = 0;
        for i in 0..self.len {
            let k = self.get(i);
            if keep(&entry_of(k)) {
                self.set(n, k);
                n += 1;
            }
        }
        for i in n..self.len {
            self.set(i, EMPTY);
        }
        self.len = n;
        self.lines.truncate((n + PAD).div_ceil(D).max(1));
        if n > 1 {
            for i in (0..=(n - 2) / D).rev() {
                self.sift_down(i);
            }
        }
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no entry is left.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e(cost: f64, a: u32, b: u32) -> Entry {
        Entry { cost, a, b }
    }

    #[test]
    fn pops_cheapest_first_and_breaks_ties_by_edge() {
        let mut q = Queue::build(vec![e(2.0, 0, 1), e(1.0, 5, 6), e(1.0, 2, 9), e(0.5, 7, 8)]);
        let order: Vec<(u32, u32)> = std::iter::from_fn(|| q.pop()).map(|e| (e.a, e.b)).collect();
        assert_eq!(order, vec![(7, 8), (2, 9), (5, 6), (0, 1)]);
    }

    #[test]
    fn retain_keeps_the_order_of_what_is_left() {
        let all: Vec<Entry> = (0..1000u32)
            .map(|i| e(((i * 7919) % 613) as f64, i, i + 1))
            .collect();
        let mut q = Queue::build(all.clone());
        q.retain(|e| e.a % 4 != 1);
        let mut want: Vec<(u64, u32)> = all
            .iter()
            .filter(|e| e.a % 4 != 1)
            .map(|e| (e.cost.to_bits(), e.a))
            .collect();
        want.sort_unstable();
        assert_eq!(q.len(), want.len());
        let got: Vec<(u64, u32)> = std::iter::from_fn(|| q.pop())
            .map(|e| (e.cost.to_bits(), e.a))
            .collect();
        assert_eq!(got, want);
        // Emptied, then used again.
        q.push(e(1.0, 2, 3));
        q.retain(|_| false);
        assert!(q.is_empty() && q.pop().is_none());
        q.push(e(2.0, 4, 5));
        q.push(e(1.0, 6, 7));
        assert_eq!(q.pop().map(|e| e.a), Some(6));
    }

    #[test]
    fn key_helpers_follow_the_order() {
        assert!(same_key(&e(1.0, 2, 3), &e(1.0, 2, 3)));
        assert!(!same_key(&e(1.0, 2, 3), &e(1.0, 2, 4)));
        assert!(not_after(&e(1.0, 2, 3), &e(1.0, 2, 3)));
        assert!(not_after(&e(1.0, 2, 3), &e(1.0, 2, 4)));
        assert!(!not_after(&e(1.5, 0, 1), &e(1.0, 2, 4)));
        assert!(not_after(&e(-1.0, 7, 8), &e(0.0, 0, 1)));
    }

    /// Random pushes and pops agree with a sorted model (a multiset of keys).
    #[test]
    fn agrees_with_a_sorted_model() {
        let mut x = 12345u64;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let init: Vec<Entry> = (0..300u32)
            .map(|i| e((i % 17) as f64, i % 13, 13 + i))
            .collect();
        let mut model: Vec<(u64, u32, u32)> =
            init.iter().map(|e| (e.cost.to_bits(), e.a, e.b)).collect();
        let mut q = Queue::build(init);
        for step in 0..20000 {
            let r = rnd() % 6;
            if step % 997 == 0 {
                // Drop a third of the entries, as the engine drops those of removed
                // vertices.
                let gone = (rnd() % 3) as u32;
                q.retain(|e| e.a % 3 != gone);
                model.retain(|x| x.1 % 3 != gone);
            } else if r < 2 {
                let c = (rnd() % 50) as f64 * 0.25;
                let (a, b) = ((rnd() % 40) as u32, 40 + (rnd() % 300) as u32);
                q.push(e(c, a, b));
                model.push((c.to_bits(), a, b));
            } else if r == 2 && !model.is_empty() {
                // Replace the top by a dearer entry, as the engine does with a stale
                // top; the second entry is the one the model pops after the top.
                model.sort_unstable_by(|x, y| y.cmp(x));
                let top = model.pop().unwrap();
                let second = model.last().copied();
                let got = q.peek_second().map(|e| (e.cost.to_bits(), e.a, e.b));
                assert_eq!(got, second, "step {step}");
                let c = f64::from_bits(top.0) + (rnd() % 8) as f64 * 0.25;
                let (a, b) = ((rnd() % 40) as u32, 40 + (rnd() % 300) as u32);
                q.replace_top(e(c, a, b));
                model.push((c.to_bits(), a, b));
            } else {
                model.sort_unstable_by(|x, y| y.cmp(x));
                let want = model.pop();
                let got = q.pop().map(|e| (e.cost.to_bits(), e.a, e.b));
                assert_eq!(got, want, "step {step}");
            }
            assert_eq!(q.len(), model.len());
        }
    }
}
