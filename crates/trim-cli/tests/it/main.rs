//! End-to-end tests of the `trim-mcap` binary: one binary, a module per topic.
mod analyze;
mod generate;
mod info;
mod solve;
