//! Outputs: the run CSV, figures, and the exporters of results ([`report`]). The files they
//! write go through [`crate::files::atomic`].

pub mod csv_out;
pub mod figure;
pub mod manifest;
pub mod page;
pub mod report;
