//! Writes the built-in paper fighter as a tabular model file on stdout:
//! `cargo run -p trim-model --example tabulate_paper_fighter > fixtures/aircraft/paper-fighter-tabular.toml`
use trim_model::{paper_table_alpha, paper_table_beta, tabulate_paper_fighter};

fn main() {
    print!(
        "{}",
        tabulate_paper_fighter(&paper_table_alpha(), &paper_table_beta())
    );
}
