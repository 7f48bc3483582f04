//! Integration tests of trim-solver: one binary, a module per topic.
mod common;
mod completeness;
mod condition_dense;
mod f16;
mod f16_trims;
mod integration;
mod linear;
mod mach;
mod numeric;
mod quadratic;
mod scheduled;
mod stability;
mod subsonic;
mod subsonic_cells;
