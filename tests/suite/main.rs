//! The integration tests: one test binary (as ripgrep has it), one module per
//! area, all sharing the fixtures and helpers in [`util`]. Run one area with
//! `cargo test --release --test suite AREA::` (for example `render::`).

mod util;

mod adaptive;
mod browser;
mod bvh;
mod bvh_input;
mod candidates;
mod cli;
mod compare;
mod data;
mod docs;
mod dofs;
mod faults;
mod formats;
mod fresh_clone;
mod graphs;
mod incremental;
mod interpolation;
mod library_run;
mod module_cycles;
mod mp4_demux;
mod mp4_encode;
mod reference;
mod render;
mod report;
mod robustness;
mod rotation;
mod safety;
