//! Integration tests of trim-solver: one binary, a module per topic.
mod common;
mod completeness;
mod integration;
mod mach;
mod numeric;
mod subsonic;
