//! The collapse queue: an indexed 4-ary min-heap of candidate edges with
//! decrease/increase-key (the addressable priority queue of QSlim's `MxHeap`, where
//! every edge knows its heap slot).
//!
//! Every edge has at most one entry. An edge is found through a hash map from its
//! endpoint pair to a stable id; the heap stores `(key, id)` and `pos[id]` tracks the
//! slot, so an entry can be re-keyed or removed in O(log n) without leaving stale
//! entries behind. The key is one 128-bit integer: the cost mapped to an
//! order-preserving `u64`, then the (smaller, larger) endpoint pair. Keys are unique
//! (one entry per edge), so the pop order is a total order and runs are deterministic.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// One candidate collapse of edge `(a, b)`, `a < b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    /// Quadric cost of the collapse.
    pub cost: f64,
    /// Smaller endpoint.
    pub a: u32,
    /// Larger endpoint.
    pub b: u32,
}

/// Multiplicative hash of a packed endpoint pair (the keys are well spread already).
#[derive(Debug, Default, Clone, Copy)]
struct PairHasher(u64);

impl Hasher for PairHasher {
    #[inline]
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }
    #[inline]
    fn write_u64(&mut self, x: u64) {
        self.0 = (x ^ (x >> 29)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        self.0 ^= self.0 >> 32;
    }
}

type PairMap = HashMap<u64, u32, BuildHasherDefault<PairHasher>>;

#[inline]
fn pair(a: u32, b: u32) -> u64 {
    ((a as u64) << 32) | b as u64
}

#[inline]
fn make_key(e: Entry) -> u128 {
    // Order-preserving map of f64 onto u64 (costs are >= 0, but stay total).
    let bits = e.cost.to_bits();
    let c = if bits >> 63 == 1 {
        !bits
    } else {
        bits | (1 << 63)
    };
    ((c as u128) << 64) | pair(e.a, e.b) as u128
}

#[inline]
fn entry_of(key: u128) -> Entry {
    let c = (key >> 64) as u64;
    let bits = if c >> 63 == 1 { c & !(1 << 63) } else { !c };
    Entry {
        cost: f64::from_bits(bits),
        a: (key >> 32) as u32,
        b: key as u32,
    }
}

/// Heap slot: the key and the id of the edge it belongs to.
#[derive(Debug, Clone, Copy)]
struct Slot {
    key: u128,
    id: u32,
}

/// Arity of the heap: 4 children per node (shallower than binary).
const D: usize = 4;

/// Indexed min-heap of [`Entry`], one entry per edge, ordered by cost, then by the
/// endpoint pair.
#[derive(Debug, Default)]
pub struct Queue {
    heap: Vec<Slot>,
    /// Heap slot of each id (`u32::MAX` when the id is free).
    pos: Vec<u32>,
    free: Vec<u32>,
    ids: PairMap,
}

impl Queue {
    /// A queue built in O(n) from the given entries (one per edge).
    pub fn build(v: impl IntoIterator<Item = Entry>) -> Queue {
        let heap: Vec<Slot> = v
            .into_iter()
            .enumerate()
            .map(|(i, e)| Slot {
                key: make_key(e),
                id: i as u32,
            })
            .collect();
        let n = heap.len();
        let mut ids = PairMap::with_capacity_and_hasher(n, Default::default());
        for s in &heap {
            ids.insert(s.key as u64, s.id);
        }
        let mut q = Queue {
            heap,
            pos: (0..n as u32).collect(),
            free: Vec::new(),
            ids,
        };
        if n > 1 {
            for i in (0..=(n - 2) / D).rev() {
                q.sift_down(i);
            }
        }
        q
    }

    #[inline]
    fn place(&mut self, i: usize, s: Slot) {
        self.heap[i] = s;
        self.pos[s.id as usize] = i as u32;
    }

    #[inline]
    fn sift_up(&mut self, mut i: usize) {
        let s = self.heap[i];
        while i > 0 {
            let p = (i - 1) / D;
            if s.key >= self.heap[p].key {
                break;
            }
            let ps = self.heap[p];
            self.place(i, ps);
            i = p;
        }
        self.place(i, s);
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
                if self.heap[c].key < self.heap[best].key {
                    best = c;
                }
            }
            if self.heap[best].key >= s.key {
                break;
            }
            let bs = self.heap[best];
            self.place(i, bs);
            i = best;
        }
        self.place(i, s);
    }

    /// Sets the entry of edge `(e.a, e.b)`: inserts it or re-keys the existing one.
    pub fn set(&mut self, e: Entry) {
        let key = make_key(e);
        let p = pair(e.a, e.b);
        if let Some(&id) = self.ids.get(&p) {
            let i = self.pos[id as usize] as usize;
            let old = self.heap[i].key;
            self.heap[i].key = key;
            if key < old {
                self.sift_up(i);
            } else if key > old {
                self.sift_down(i);
            }
            return;
        }
        let id = match self.free.pop() {
            Some(id) => id,
            None => {
                self.pos.push(0);
                self.pos.len() as u32 - 1
            }
        };
        self.ids.insert(p, id);
        self.heap.push(Slot { key, id });
        let i = self.heap.len() - 1;
        self.sift_up(i);
    }

    /// Whether edge `(a, b)` (`a < b`) has an entry.
    #[inline]
    pub fn contains(&self, a: u32, b: u32) -> bool {
        self.ids.contains_key(&pair(a, b))
    }

    /// Removes the entry of edge `(a, b)` (`a < b`), if any.
    pub fn remove(&mut self, a: u32, b: u32) {
        if let Some(id) = self.ids.remove(&pair(a, b)) {
            let i = self.pos[id as usize] as usize;
            self.take_at(i);
        }
    }

    fn take_at(&mut self, i: usize) -> Slot {
        let out = self.heap[i];
        self.pos[out.id as usize] = u32::MAX;
        self.free.push(out.id);
        let last = self.heap.pop().expect("slot exists");
        if i < self.heap.len() {
            self.place(i, last);
            if i > 0 && last.key < self.heap[(i - 1) / D].key {
                self.sift_up(i);
            } else {
                self.sift_down(i);
            }
        }
        out
    }

    /// The cheapest entry, if any.
    #[inline]
    pub fn peek(&self) -> Option<Entry> {
        self.heap.first().map(|s| entry_of(s.key))
    }

    /// Removes and returns the cheapest entry.
    pub fn pop(&mut self) -> Option<Entry> {
        if self.heap.is_empty() {
            return None;
        }
        let s = self.take_at(0);
        self.ids.remove(&(s.key as u64));
        Some(entry_of(s.key))
    }

    /// Number of entries.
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
    fn rekey_and_remove() {
        let mut q = Queue::build(vec![e(2.0, 0, 1), e(1.0, 5, 6), e(3.0, 2, 9)]);
        q.set(e(0.25, 2, 9)); // decrease
        q.set(e(4.0, 5, 6)); // increase
        q.set(e(1.5, 3, 4)); // insert
        q.remove(0, 1);
        q.remove(0, 2); // absent: no-op
        assert!(!q.contains(0, 1) && q.contains(3, 4));
        let order: Vec<(f64, u32, u32)> = std::iter::from_fn(|| q.pop())
            .map(|e| (e.cost, e.a, e.b))
            .collect();
        assert_eq!(order, vec![(0.25, 2, 9), (1.5, 3, 4), (4.0, 5, 6)]);
        assert!(q.is_empty());
    }

    /// Random sets, removes and pops agree with a sorted map model.
    #[test]
    fn agrees_with_a_sorted_model() {
        let mut x = 12345u64;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut model: std::collections::BTreeMap<(u32, u32), f64> = Default::default();
        let mut q = Queue::build((0..300u32).map(|i| e((i % 17) as f64, i % 13, 13 + i)));
        for i in 0..300u32 {
            model.insert((i % 13, 13 + i), (i % 17) as f64);
        }
        for step in 0..20000 {
            let (a, b) = ((rnd() % 40) as u32, 40 + (rnd() % 300) as u32);
            match rnd() % 5 {
                0 | 1 => {
                    let c = (rnd() % 50) as f64 * 0.25;
                    q.set(e(c, a, b));
                    model.insert((a, b), c);
                }
                2 => {
                    q.remove(a, b);
                    model.remove(&(a, b));
                }
                _ => {
                    let best = model.iter().map(|(&(a, b), &c)| (c.to_bits(), a, b)).min();
                    let got = q.pop().map(|e| (e.cost.to_bits(), e.a, e.b));
                    assert_eq!(got, best, "step {step}");
                    if let Some((_, a, b)) = best {
                        model.remove(&(a, b));
                    }
                }
            }
            assert_eq!(q.len(), model.len());
        }
    }
}
