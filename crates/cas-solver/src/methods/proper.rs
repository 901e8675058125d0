//! Proper policies: which classes a policy fails from, and the repair that makes it proper.

use crate::kernel::NONE;
use crate::reduction::quotient::Quotient;

/// Classes from which `pol` does not reach the goal with probability 1.
pub(crate) fn improper_states(w: &Quotient, pol: &[u32]) -> Vec<bool> {
    let n = w.n();
    // Reverse edges of the chain.
    let mut start = vec![0usize; n + 1];
    for &r in pol {
        for &t in &w.csr.col[w.csr.nz(r as usize)] {
            start[t as usize + 1] += 1;
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut preds = vec![0u32; start[n]];
    for (s, &r) in pol.iter().enumerate() {
        for &t in &w.csr.col[w.csr.nz(r as usize)] {
            preds[fill[t as usize]] = s as u32;
            fill[t as usize] += 1;
        }
    }
    let bfs = |seed: &mut Vec<bool>| {
        let mut queue: Vec<u32> = (0..n as u32).filter(|&s| seed[s as usize]).collect();
        let mut head = 0;
        while head < queue.len() {
            let t = queue[head] as usize;
            head += 1;
            for &p in &preds[start[t]..start[t + 1]] {
                if !seed[p as usize] {
                    seed[p as usize] = true;
                    queue.push(p);
                }
            }
        }
    };
    let mut reach_goal: Vec<bool> = pol.iter().map(|&r| w.goal_mass[r as usize] > 0.0).collect();
    bfs(&mut reach_goal);
    // States that can reach a state that cannot reach the goal are improper too.
    let mut bad: Vec<bool> = reach_goal.iter().map(|&g| !g).collect();
    bfs(&mut bad);
    bad
}

/// Makes `pol` proper: classes from which it fails are re-assigned layer by layer, backward
/// from the proper part, each to the row with the lowest `score` among those with a positive
/// probability of reaching an already fixed class or the goal. Returns how many changed.
pub(crate) fn repair(w: &Quotient, pol: &mut [u32], score: impl Fn(usize) -> f64) -> usize {
    let bad = improper_states(w, pol);
    if !bad.iter().any(|&b| b) {
        return 0;
    }
    let n = w.n();
    let mut fixed: Vec<bool> = bad.iter().map(|&b| !b).collect();
    // (successor, bad class) edges over all rows of bad classes.
    let mut edges: Vec<(u32, u32)> = Vec::new();
    for s in (0..n).filter(|&s| bad[s]) {
        for r in w.csr.rows(s) {
            for &t in &w.csr.col[w.csr.nz(r)] {
                edges.push((t, s as u32));
            }
        }
    }
    edges.sort_unstable();
    edges.dedup();
    let mut frontier: Vec<u32> = (0..n as u32).filter(|&s| fixed[s as usize]).collect();
    let mut candidates: Vec<u32> = (0..n as u32)
        .filter(|&s| bad[s as usize] && w.csr.rows(s as usize).any(|r| w.goal_mass[r] > 0.0))
        .collect();
    let mut changed = 0;
    loop {
        for &t in &frontier {
            let lo = edges.partition_point(|e| e.0 < t);
            for &(_, s) in edges[lo..].iter().take_while(|e| e.0 == t) {
                if !fixed[s as usize] {
                    candidates.push(s);
                }
            }
        }
        candidates.sort_unstable();
        candidates.dedup();
        if candidates.is_empty() {
            break;
        }
        let chosen: Vec<(u32, u32)> = candidates
            .iter()
            .map(|&s| {
                let mut best = (f64::INFINITY, NONE);
                for r in w.csr.rows(s as usize) {
                    let ok = w.goal_mass[r] > 0.0
                        || w.csr.col[w.csr.nz(r)].iter().any(|&t| fixed[t as usize]);
                    if ok && (best.1 == NONE || score(r) < best.0) {
                        best = (score(r), r as u32);
                    }
                }
                (s, best.1)
            })
            .collect();
        for &(s, r) in &chosen {
            fixed[s as usize] = true;
            if pol[s as usize] != r {
                pol[s as usize] = r;
                changed += 1;
            }
        }
        frontier = chosen.iter().map(|&(s, _)| s).collect();
        candidates.clear();
    }
    debug_assert!(fixed.iter().all(|&f| f), "repair left a class unfixed");
    changed
}
