//! Dense node and edge storage with generational handles.
//!
//! Live nodes occupy the dense indices `0..len`; removing a node moves the
//! last one into its place (so the hot loops never skip holes). Public
//! [`NodeId`](crate::NodeId)s go through a slot table with generation counts,
//! so a handle to a removed node fails safely instead of naming another.
//! Edges are dense too, each node keeps an adjacency list of
//! `(neighbour, edge)` pairs: the first [`ADJ_INLINE`] in one 64-byte
//! record per node (GNG degrees are small, 3-6 typically), the rest in a
//! per-node spill vector.

/// A neighbour entry: the other node and the edge's index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Adj {
    pub node: u32,
    pub edge: u32,
}

/// An edge between two dense node indices, with its age.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Edge {
    pub a: u32,
    pub b: u32,
    pub age: u32,
}

/// Neighbour entries stored inline per node.
pub(crate) const ADJ_INLINE: usize = 7;

/// The inline part of a node's adjacency list: one cache line.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub(crate) struct AdjList {
    pub len: u32,
    pub inline: [Adj; ADJ_INLINE],
}

impl AdjList {
    const EMPTY: AdjList = AdjList {
        len: 0,
        inline: [Adj { node: 0, edge: 0 }; ADJ_INLINE],
    };
}

/// Slot table entry: where a handle's node lives now, and its generation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Slot {
    pub dense: u32,
    pub generation: u32,
}

pub(crate) const FREE: u32 = u32::MAX;

/// The graph: node attributes in parallel arrays, coordinates per axis.
#[derive(Debug, Clone)]
pub(crate) struct Graph<const D: usize> {
    /// Reference vectors, by dense index.
    pub pos: Vec<[f32; D]>,
    /// Stored (lazily scaled) error of each node.
    pub error: Vec<f64>,
    /// Stored (lazily scaled) utility of each node.
    pub utility: Vec<f64>,
    pub adj: Vec<AdjList>,
    /// Entries past the first `ADJ_INLINE` of each node.
    pub adj_spill: Vec<Vec<Adj>>,
    pub slot_of: Vec<u32>,
    pub slots: Vec<Slot>,
    pub free_slots: Vec<u32>,
    pub edges: Vec<Edge>,
}

impl<const D: usize> Graph<D> {
    pub fn new() -> Self {
        Graph {
            pos: Vec::new(),
            error: Vec::new(),
            utility: Vec::new(),
            adj: Vec::new(),
            adj_spill: Vec::new(),
            slot_of: Vec::new(),
            slots: Vec::new(),
            free_slots: Vec::new(),
            edges: Vec::new(),
        }
    }

    #[inline]
    pub fn len(&self) -> usize {
        self.error.len()
    }

    #[inline]
    pub fn position(&self, i: u32) -> [f32; D] {
        self.pos[i as usize]
    }

    /// Appends a node; returns its dense index.
    pub fn add_node(&mut self, pos: &[f32; D], error: f64, utility: f64) -> u32 {
        let i = self.len() as u32;
        self.pos.push(*pos);
        self.error.push(error);
        self.utility.push(utility);
        self.adj.push(AdjList::EMPTY);
        self.adj_spill.push(Vec::new());
        let slot = match self.free_slots.pop() {
            Some(s) => {
                self.slots[s as usize].dense = i;
                s
            }
            None => {
                self.slots.push(Slot {
                    dense: i,
                    generation: 0,
                });
                (self.slots.len() - 1) as u32
            }
        };
        self.slot_of.push(slot);
        i
    }

    /// Number of edges at node `i`.
    #[inline(always)]
    pub fn degree(&self, i: u32) -> usize {
        self.adj[i as usize].len as usize
    }

    /// The `k`-th neighbour entry of node `i` (`k < degree(i)`).
    #[inline(always)]
    pub fn adj_at(&self, i: u32, k: usize) -> Adj {
        if k < ADJ_INLINE {
            self.adj[i as usize].inline[k]
        } else {
            self.adj_spill[i as usize][k - ADJ_INLINE]
        }
    }

    #[inline(always)]
    fn adj_at_mut(&mut self, i: u32, k: usize) -> &mut Adj {
        if k < ADJ_INLINE {
            &mut self.adj[i as usize].inline[k]
        } else {
            &mut self.adj_spill[i as usize][k - ADJ_INLINE]
        }
    }

    /// The neighbour entries of node `i`.
    pub fn adj_iter(&self, i: u32) -> impl Iterator<Item = Adj> + '_ {
        let list = &self.adj[i as usize];
        let n = (list.len as usize).min(ADJ_INLINE);
        list.inline[..n]
            .iter()
            .chain(self.adj_spill[i as usize].iter())
            .copied()
    }

    fn adj_push(&mut self, i: u32, a: Adj) {
        let list = &mut self.adj[i as usize];
        let n = list.len as usize;
        if n < ADJ_INLINE {
            list.inline[n] = a;
        } else {
            self.adj_spill[i as usize].push(a);
        }
        list.len += 1;
    }

    /// Removes the entry of node `i` for edge `e` (the last entry fills
    /// the hole).
    fn adj_remove_edge(&mut self, i: u32, e: u32) {
        let n = self.degree(i);
        let Some(k) = (0..n).find(|&k| self.adj_at(i, k).edge == e) else {
            return;
        };
        let last = n - 1;
        if k != last {
            let moved = self.adj_at(i, last);
            *self.adj_at_mut(i, k) = moved;
        }
        if last >= ADJ_INLINE {
            self.adj_spill[i as usize].pop();
        }
        self.adj[i as usize].len -= 1;
    }

    /// Index of the edge between `a` and `b`, if any.
    #[inline]
    pub fn find_edge(&self, a: u32, b: u32) -> Option<u32> {
        let (x, y) = if self.degree(a) <= self.degree(b) {
            (a, b)
        } else {
            (b, a)
        };
        let list = &self.adj[x as usize];
        let n = list.len as usize;
        for e in &list.inline[..n.min(ADJ_INLINE)] {
            if e.node == y {
                return Some(e.edge);
            }
        }
        if n > ADJ_INLINE {
            return self.adj_spill[x as usize]
                .iter()
                .find(|e| e.node == y)
                .map(|e| e.edge);
        }
        None
    }

    /// Adds an edge of age 0 (the caller checks it does not exist yet).
    pub fn add_edge(&mut self, a: u32, b: u32) -> u32 {
        let e = self.edges.len() as u32;
        self.edges.push(Edge { a, b, age: 0 });
        self.adj_push(a, Adj { node: b, edge: e });
        self.adj_push(b, Adj { node: a, edge: e });
        e
    }

    /// Removes edge `e`, moving the last edge into its index.
    pub fn remove_edge(&mut self, e: u32) {
        let Edge { a, b, .. } = self.edges[e as usize];
        self.adj_remove_edge(a, e);
        self.adj_remove_edge(b, e);
        let last = (self.edges.len() - 1) as u32;
        self.edges.swap_remove(e as usize);
        if e != last {
            let Edge { a, b, .. } = self.edges[e as usize];
            for n in [a, b] {
                if let Some(k) = (0..self.degree(n)).find(|&k| self.adj_at(n, k).edge == last) {
                    self.adj_at_mut(n, k).edge = e;
                }
            }
        }
    }

    /// Removes node `i`, which must have no edges left. The last node moves
    /// into index `i`; returns the index it moved from, if one moved.
    pub fn remove_isolated_node(&mut self, i: u32) -> Option<u32> {
        debug_assert_eq!(self.degree(i), 0);
        let last = (self.len() - 1) as u32;
        let slot = self.slot_of[i as usize];
        let s = &mut self.slots[slot as usize];
        s.dense = FREE;
        s.generation = s.generation.wrapping_add(1);
        self.free_slots.push(slot);
        self.pos.swap_remove(i as usize);
        self.error.swap_remove(i as usize);
        self.utility.swap_remove(i as usize);
        self.adj.swap_remove(i as usize);
        self.adj_spill.swap_remove(i as usize);
        self.slot_of.swap_remove(i as usize);
        if i == last {
            return None;
        }
        // `last` now lives at `i`: rename it in its edges and neighbours.
        self.slots[self.slot_of[i as usize] as usize].dense = i;
        for k in 0..self.degree(i) {
            let Adj { node, edge } = self.adj_at(i, k);
            let ed = &mut self.edges[edge as usize];
            if ed.a == last {
                ed.a = i;
            } else {
                ed.b = i;
            }
            if let Some(j) = (0..self.degree(node)).find(|&j| self.adj_at(node, j).edge == edge) {
                self.adj_at_mut(node, j).node = i;
            }
        }
        Some(last)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn consistent<const D: usize>(g: &Graph<D>) {
        for (e, ed) in g.edges.iter().enumerate() {
            let want_a = Adj {
                node: ed.b,
                edge: e as u32,
            };
            let want_b = Adj {
                node: ed.a,
                edge: e as u32,
            };
            assert!(g.adj_iter(ed.a).any(|x| x == want_a));
            assert!(g.adj_iter(ed.b).any(|x| x == want_b));
        }
        let total: usize = (0..g.len() as u32).map(|i| g.degree(i)).sum();
        assert_eq!(total, 2 * g.edges.len());
        for (i, &s) in g.slot_of.iter().enumerate() {
            assert_eq!(g.slots[s as usize].dense, i as u32);
        }
    }

    #[test]
    fn removal_keeps_everything_consistent() {
        let mut g = Graph::<2>::new();
        for k in 0..5 {
            g.add_node(&[k as f32, 0.0], k as f64, 0.0);
        }
        g.add_edge(0, 1);
        g.add_edge(1, 4);
        g.add_edge(4, 3);
        g.add_edge(2, 3);
        consistent(&g);
        let e = g.find_edge(0, 1).unwrap();
        g.remove_edge(e);
        consistent(&g);
        assert_eq!(g.remove_isolated_node(0), Some(4));
        consistent(&g);
        // the old node 4 (x = 4) now sits at index 0 with its edges
        assert_eq!(g.position(0), [4.0, 0.0]);
        assert!(g.find_edge(0, 1).is_some());
        assert!(g.find_edge(0, 3).is_some());
        assert_eq!(g.len(), 4);
    }

    #[test]
    fn high_degree_spills_and_survives_removals() {
        let mut g = Graph::<1>::new();
        for k in 0..14 {
            g.add_node(&[k as f32], 0.0, 0.0);
        }
        for k in 1..14 {
            g.add_edge(0, k);
        }
        assert_eq!(g.degree(0), 13);
        consistent(&g);
        for k in [3u32, 12, 1, 9] {
            let e = g.find_edge(0, k).unwrap();
            g.remove_edge(e);
            consistent(&g);
            assert!(g.find_edge(0, k).is_none());
        }
        assert_eq!(g.degree(0), 9);
        // remove an isolated node so that the hub's neighbour is renamed
        assert_eq!(g.remove_isolated_node(3), Some(13));
        consistent(&g);
        assert!(g.find_edge(0, 3).is_some());
        assert_eq!(g.position(3), [13.0]);
    }
}
