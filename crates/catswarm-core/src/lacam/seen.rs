//! The (step, node) pairs one space-time A* has reached, each with its parent node
//! ([`super::lns`]): a dense array kept from search to search and stamped, when the grid's nodes
//! times the steps the search may reach fit in [`DENSE_PAIRS`] (grown as later steps are reached), else a hash map. The answers are
//! the same either way; the array spares the hashing, which was a fifth of the refinement's time.

use super::reserve::FxMap;

/// (step, node) pairs up to which the array is used (8 bytes each: 32 MB at most).
const DENSE_PAIRS: usize = 1 << 22;

pub(crate) struct Seen {
    nodes: usize,
    /// Per pair `step * nodes + node`: the search that reached it last, and from which node.
    stamp: Vec<u32>,
    parent: Vec<u32>,
    /// The current search's stamp (0 is never one).
    now: u32,
    dense: bool,
    map: FxMap<u64, u32>,
    /// The next space-time A*'s tie mask (its open list orders equal `f` and step by the node
    /// XOR this; 0, the default, keeps the lower node first): set by the refinement under
    /// MAPF's rule, where a new order per search lets a replanned robot take another of its
    /// equally short paths (issue 10, session 10).
    pub tie: u32,
}

#[inline]
fn key(t: u32, v: u32) -> u64 {
    ((t as u64) << 32) | v as u64
}

impl Seen {
    pub fn new(nodes: usize) -> Seen {
        Seen {
            nodes,
            stamp: Vec::new(),
            parent: Vec::new(),
            now: 0,
            dense: false,
            map: FxMap::default(),
            tie: 0,
        }
    }

    /// Forgets every pair, for a search that reaches no step beyond `last`.
    pub fn begin(&mut self, last: u32) {
        let pairs = (last as usize + 1).saturating_mul(self.nodes);
        self.dense = pairs <= DENSE_PAIRS;
        if !self.dense {
            self.map.clear();
            return;
        }
        self.now = self.now.wrapping_add(1);
        if self.now == 0 {
            self.stamp.fill(0);
            self.now = 1;
        }
    }

    /// Records that `(t, v)` was reached from `from`, unless it was reached before; whether it
    /// was new.
    #[inline]
    pub fn reach(&mut self, t: u32, v: u32, from: u32) -> bool {
        if !self.dense {
            return match self.map.entry(key(t, v)) {
                std::collections::hash_map::Entry::Vacant(e) => {
                    e.insert(from);
                    true
                }
                std::collections::hash_map::Entry::Occupied(_) => false,
            };
        }
        let k = t as usize * self.nodes + v as usize;
        if k >= self.stamp.len() {
            // Grown as the searches reach later steps (by halves, at most to the bound).
            let len = (k + 1).max(self.stamp.len() * 3 / 2).min(DENSE_PAIRS);
            self.stamp.resize(len, 0);
            self.parent.resize(len, 0);
        }
        if self.stamp[k] == self.now {
            return false;
        }
        self.stamp[k] = self.now;
        self.parent[k] = from;
        true
    }

    /// The node from which `(t, v)` was reached (it must have been).
    #[inline]
    pub fn parent(&self, t: u32, v: u32) -> u32 {
        if self.dense {
            self.parent[t as usize * self.nodes + v as usize]
        } else {
            self.map[&key(t, v)]
        }
    }

    /// The path that reached `(t, v)`, from step `t0` (where its search started).
    pub fn unwind(&self, t0: u32, mut t: u32, mut v: u32) -> Vec<u32> {
        let mut path = vec![v];
        while t > t0 {
            v = self.parent(t, v);
            t -= 1;
            path.push(v);
        }
        path.reverse();
        path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The array and the map give the same answers, and a new search forgets the last one.
    #[test]
    fn a_new_search_forgets_the_pairs_the_last_one_reached() {
        for nodes in [10, DENSE_PAIRS] {
            let mut s = Seen::new(nodes);
            s.begin(5);
            assert_eq!(s.dense, nodes == 10);
            assert!(s.reach(0, 3, u32::MAX));
            assert!(s.reach(1, 4, 3));
            assert!(!s.reach(1, 4, 7));
            assert!(s.reach(2, 5, 4));
            assert_eq!(s.unwind(0, 2, 5), vec![3, 4, 5]);
            assert_eq!(s.unwind(1, 2, 5), vec![4, 5]);
            s.begin(5);
            assert!(s.reach(1, 4, 9));
        }
    }
}
