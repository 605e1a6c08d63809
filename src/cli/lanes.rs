//! `--lanes N` of `tune` and `compare`: how many runs are stepped together in SIMD lanes
//! ([`crate::batch`]). Results are the same bits with any lane count; only the speed changes.

use clap::Args;

use super::InputError;
use crate::batch::Isa;

/// The lane-count flag, shared by the subcommands that run many independent runs.
#[derive(Debug, Args, Clone)]
pub struct LanesArgs {
    /// Runs stepped together per core: 1 (one at a time, the scalar run loop), 4 (AVX2) or 8
    /// (AVX2 in register pairs, or AVX-512 without AVX2). Default: `SUSP_ISA` (scalar, avx2,
    /// avx2x8, avx512) if set, else 8 where the CPU has AVX2 (measured fastest here), else the
    /// widest it has. The results are the same bits with any value.
    #[arg(long, value_name = "N")]
    pub lanes: Option<usize>,
}

impl LanesArgs {
    /// The instruction set: `--lanes`, else `SUSP_ISA`, else [`Isa::detect`]; an input error
    /// (exit 2) naming the flag or variable, its value and what this CPU offers if unavailable.
    pub fn isa(&self) -> Result<Isa, InputError> {
        let offered = || {
            let mut widths: Vec<(usize, Vec<&str>)> = Vec::new();
            for isa in Isa::available() {
                match widths.iter_mut().find(|(w, _)| *w == isa.width()) {
                    Some((_, names)) => names.push(isa.name()),
                    None => widths.push((isa.width(), vec![isa.name()])),
                }
            }
            widths
                .iter()
                .map(|(w, names)| format!("{w} ({})", names.join(" or ")))
                .collect::<Vec<_>>()
                .join(", ")
        };
        match self.lanes {
            Some(n) => Isa::of_width(n)
                .filter(|isa| isa.is_available())
                .ok_or_else(|| {
                    InputError(format!(
                        "--lanes {n}: this CPU runs {} lanes; use one of those",
                        offered()
                    ))
                }),
            None => Isa::from_env()
                .map_err(|e| InputError(format!("SUSP_ISA: {e}; this CPU offers {}", offered()))),
        }
    }
}
