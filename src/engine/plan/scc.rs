//! The strongly connected components of a dependency graph, by Tarjan's algorithm run
//! without recursion.

/// The components of the graph of nodes `0..n` in which node v depends on the nodes
/// `deps(v)`: each component's nodes ascending, and the components in an order in which
/// every one comes after those it depends on.
///
/// Written here rather than taken from petgraph: its Tarjan recurses once per node (a
/// mission of 10^5 events overflows the stack), and its Kosaraju needs the graph built
/// and both directions walked; the solver finds these components on every solve, where
/// building the graph was a fifth of a small mission's instructions. Tarjan's own order is the one needed: a
/// component is complete only after every component it reaches, its dependencies.
pub(super) fn components<const K: usize>(
    n: usize,
    deps: impl Fn(usize) -> [Option<usize>; K],
) -> Components {
    let mut t = Tarjan {
        visit: vec![(UNSEEN, 0); n],
        stack: Vec::with_capacity(n),
        walk: Vec::with_capacity(n),
        next_index: 0,
        out: Components {
            order: Vec::with_capacity(n),
            ends: Vec::with_capacity(n),
        },
    };
    for root in 0..n {
        if t.visit[root].0 != UNSEEN {
            continue;
        }
        t.enter(root);
        while let Some(top) = t.walk.last_mut() {
            let (v, slot) = *top;
            if slot < K {
                top.1 += 1;
                if let Some(w) = deps(v)[slot] {
                    match t.visit[w] {
                        (UNSEEN, _) => t.enter(w),
                        // Visited and in no component yet: on the stack.
                        (index_w, low_w) if low_w != CLOSED => {
                            t.visit[v].1 = t.visit[v].1.min(index_w)
                        }
                        _ => {}
                    }
                }
                continue;
            }
            t.walk.pop();
            let (index_v, low_v) = t.visit[v];
            if let Some(&(parent, _)) = t.walk.last() {
                t.visit[parent].1 = t.visit[parent].1.min(low_v);
            }
            if low_v == index_v {
                t.close(v);
            }
        }
    }
    t.out
}

/// Strongly connected components, all in one vector: component k is
/// `order[ends[k - 1]..ends[k]]` (from 0 for the first), its nodes ascending.
#[derive(Debug, Default)]
pub(super) struct Components {
    /// Every node, component after component.
    pub order: Vec<usize>,
    /// Where each component ends in `order`.
    pub ends: Vec<usize>,
}

impl Components {
    /// The components' ranges in `order`, in order.
    pub fn ranges(&self) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        let starts = std::iter::once(0).chain(self.ends.iter().copied());
        starts.zip(self.ends.iter().copied()).map(|(a, b)| a..b)
    }
}

const UNSEEN: usize = usize::MAX;
/// The lowest index of a node already in a component (it is no longer on the stack and
/// lowers no other's).
const CLOSED: usize = usize::MAX;

/// Tarjan's state: each node's visit index and lowest index reached, the stack of nodes
/// not yet in a component, the depth-first walk (each node on it with the next of its
/// dependencies to visit), and the components found.
struct Tarjan {
    visit: Vec<(usize, usize)>,
    stack: Vec<usize>,
    walk: Vec<(usize, usize)>,
    next_index: usize,
    out: Components,
}

impl Tarjan {
    fn enter(&mut self, v: usize) {
        self.visit[v] = (self.next_index, self.next_index);
        self.next_index += 1;
        self.stack.push(v);
        self.walk.push((v, 0));
    }

    /// Closes the component whose root is `v`: the stack down to it, ascending.
    fn close(&mut self, v: usize) {
        let start = self
            .stack
            .iter()
            .rposition(|&u| u == v)
            .expect("a root is on the stack");
        let from = self.out.order.len();
        for u in self.stack.drain(start..) {
            self.visit[u].1 = CLOSED;
            self.out.order.push(u);
        }
        self.out.order[from..].sort_unstable();
        self.out.ends.push(self.out.order.len());
    }
}

#[cfg(test)]
mod tests {
    use super::components;

    /// The components as one vector each.
    fn sets<const K: usize>(
        n: usize,
        deps: impl Fn(usize) -> [Option<usize>; K],
    ) -> Vec<Vec<usize>> {
        let c = components(n, deps);
        c.ranges().map(|r| c.order[r].to_vec()).collect()
    }

    /// Every edge goes from a component to itself or to one earlier, and the components
    /// are the sets of nodes that reach each other, on graphs whose components are known.
    #[test]
    fn components_are_the_cycles_with_dependencies_first() {
        // 0 <- 1 <- 2 <- 0 is a cycle; 3 depends on 2; 4 alone; 5 <-> 6, and 6 on 4.
        let deps = |v: usize| -> [Option<usize>; 2] {
            match v {
                0 => [Some(2), None],
                1 => [Some(0), None],
                2 => [Some(1), None],
                3 => [Some(2), None],
                5 => [Some(6), None],
                6 => [Some(5), Some(4)],
                _ => [None, None],
            }
        };
        let c = sets(7, deps);
        let at = |v: usize| c.iter().position(|m| m.contains(&v)).unwrap();
        assert_eq!(c.len(), 4);
        assert_eq!(c[at(0)], vec![0, 1, 2]);
        assert_eq!(c[at(5)], vec![5, 6]);
        assert!(at(3) > at(0) && at(6) > at(4));
        for v in 0..7 {
            for w in deps(v).into_iter().flatten() {
                assert!(at(w) <= at(v), "{v} depends on {w}");
            }
        }
    }

    /// A chain of 10^6 nodes (each on the one before) walks without recursion: as many
    /// components as nodes, in the chain's order.
    #[test]
    fn a_long_chain_does_not_recurse() {
        let n = 1_000_000;
        let c = sets(n, |v| [v.checked_sub(1)]);
        assert_eq!(c.len(), n);
        assert!(c.iter().enumerate().all(|(k, m)| m == &vec![k]));
        // And one cycle through all of them.
        let c = sets(n, |v| [Some((v + n - 1) % n)]);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].len(), n);
    }
}
