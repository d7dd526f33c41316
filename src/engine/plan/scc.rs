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
) -> Vec<Vec<usize>> {
    let mut t = Tarjan {
        index: vec![UNSEEN; n],
        low: vec![0; n],
        on_stack: vec![false; n],
        stack: Vec::with_capacity(n),
        walk: Vec::with_capacity(n),
        next_index: 0,
    };
    let mut out = Vec::with_capacity(n);
    for root in 0..n {
        if t.index[root] != UNSEEN {
            continue;
        }
        t.enter(root);
        while let Some(top) = t.walk.last_mut() {
            let (v, slot) = *top;
            if slot < K {
                top.1 += 1;
                match deps(v)[slot] {
                    Some(w) if t.index[w] == UNSEEN => t.enter(w),
                    Some(w) if t.on_stack[w] => t.low[v] = t.low[v].min(t.index[w]),
                    _ => {}
                }
                continue;
            }
            t.walk.pop();
            if let Some(&(parent, _)) = t.walk.last() {
                t.low[parent] = t.low[parent].min(t.low[v]);
            }
            if t.low[v] == t.index[v] {
                out.push(t.close(v));
            }
        }
    }
    out
}

const UNSEEN: usize = usize::MAX;

/// Tarjan's state: each node's visit index and lowest index reached, the stack of nodes
/// not yet in a component, and the depth-first walk (each node on it with the next of
/// its dependencies to visit).
struct Tarjan {
    index: Vec<usize>,
    low: Vec<usize>,
    on_stack: Vec<bool>,
    stack: Vec<usize>,
    walk: Vec<(usize, usize)>,
    next_index: usize,
}

impl Tarjan {
    fn enter(&mut self, v: usize) {
        self.index[v] = self.next_index;
        self.low[v] = self.next_index;
        self.next_index += 1;
        self.stack.push(v);
        self.on_stack[v] = true;
        self.walk.push((v, 0));
    }

    /// The component whose root is `v`: the stack down to it, ascending.
    fn close(&mut self, v: usize) -> Vec<usize> {
        let start = self
            .stack
            .iter()
            .rposition(|&u| u == v)
            .expect("a root is on the stack");
        let mut members = self.stack.split_off(start);
        for &u in &members {
            self.on_stack[u] = false;
        }
        members.sort_unstable();
        members
    }
}

#[cfg(test)]
mod tests {
    use super::components;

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
        let c = components(7, deps);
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
        let c = components(n, |v| [v.checked_sub(1)]);
        assert_eq!(c.len(), n);
        assert!(c.iter().enumerate().all(|(k, m)| m == &vec![k]));
        // And one cycle through all of them.
        let c = components(n, |v| [Some((v + n - 1) % n)]);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].len(), n);
    }
}
