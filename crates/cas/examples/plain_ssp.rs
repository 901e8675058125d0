//! An SSP of your own, without levels of autonomy: the `Ssp` trait implemented by hand,
//! compiled and solved, then a generated grid world.
//!
//! `cargo run -p cas --example plain_ssp`.

use cas::prelude::*;
use cas::ssp::generate::GridWorld;

/// Sending a packet over a lossy link: `send` (cost 1) gets through with probability 0.6,
/// `resend_reliably` (cost 3) always; after two losses the link is `down` and only the
/// reliable channel works.
///
/// States: 0 `fresh`, 1 `lost once`, 2 `down`, 3 `delivered` (the goal).
struct LossyLink;

const NAMES: [&str; 4] = ["fresh", "lost once", "down", "delivered"];
/// Action 0 is `send`, action 1 `resend_reliably`.
fn send() -> ActionId {
    ActionId::new(0)
}

fn reliable() -> ActionId {
    ActionId::new(1)
}

impl Ssp for LossyLink {
    fn n_states(&self) -> usize {
        4
    }
    fn initial_state(&self) -> StateId {
        StateId::new(0)
    }
    fn is_goal(&self, s: StateId) -> bool {
        s.index() == 3
    }
    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
        match s.index() {
            0 | 1 => acc.extend([send(), reliable()]),
            2 => acc.push(reliable()),
            _ => {}
        }
    }
    fn successors(&self, s: StateId, a: ActionId, acc: &mut Vec<Successor>) {
        let delivered = StateId::new(3);
        if a == reliable() {
            acc.push(Successor::new(delivered, 1.0));
        } else {
            // Ascending by state, as the trait asks.
            acc.push(Successor::new(StateId::new(s.index() + 1), 0.4));
            acc.push(Successor::new(delivered, 0.6));
        }
    }
    fn cost(&self, _s: StateId, a: ActionId) -> f64 {
        if a == reliable() { 3.0 } else { 1.0 }
    }
}

fn main() -> Result<(), cas::Error> {
    let solver = SolverConfig::default();
    let solution = cas::solve_ssp(&LossyLink, &solver)?;
    println!("A lossy link ({}):", solution.method.name());
    for (s, name) in NAMES.iter().enumerate() {
        let action = match solution.policy[s] {
            Some(a) if a == send() => "send",
            Some(_) => "resend reliably",
            None => "-",
        };
        println!("  {name:<10} V = {:.4}  {action}", solution.values[s]);
    }

    let grid = GridWorld {
        width: 4,
        height: 3,
        slip: 0.2,
    };
    let solution = cas::solve_ssp(&grid, &solver)?;
    println!("\nA 4 x 3 grid world with slip 0.2, expected moves to the bottom-right corner:");
    for row in 0..grid.height {
        let cells: Vec<String> = (0..grid.width)
            .map(|col| format!("{:6.2}", solution.values[row * grid.width + col]))
            .collect();
        println!("  {}", cells.join(" "));
    }
    Ok(())
}
