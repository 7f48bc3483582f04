use std::collections::BTreeMap;
use trim_solver::{model::Aircraft, numeric::Rng, subsonic::SubsonicSolver};
fn main() {
    let ac = Aircraft::paper_fighter();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    let mut rng = Rng::new(1);
    let mut counts = BTreeMap::new();
    let mut first = BTreeMap::new();
    for _ in 0..100000 {
        let a = [
            rng.range(-1.5, 1.5),
            rng.range(-3.1, 3.1),
            rng.range(-0.4, 1.4),
            rng.range(-0.4, 0.4),
        ];
        let sol = s.solve(a[0], a[1], a[2], a[3]);
        for r in sol.roots {
            *counts.entry(r.status).or_insert(0) += 1;
            first.entry(r.status).or_insert(a);
        }
    }
    println!("{counts:?}\n{first:?}");
}
