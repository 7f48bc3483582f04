//! End-to-end tests of the `trim-mcap` binary: one binary, a module per topic.
mod generate;
mod info;
mod solve;
