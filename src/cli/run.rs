//! `vigil run WORLD`: simulate, write the outputs, check `[expect]`.

use std::path::PathBuf;
use std::process::ExitCode;

use super::CliError;

#[allow(dead_code)] // wired to the runner in the next commit
pub struct RunArgs {
    pub world: PathBuf,
    pub out: Option<PathBuf>,
    pub kinematic: bool,
    pub seed: Option<u64>,
    pub duration: Option<f64>,
    pub json: bool,
    pub quiet: bool,
}

pub fn run(args: &RunArgs) -> Result<ExitCode, CliError> {
    let overrides = vigil::world::Overrides { seed: args.seed, duration: args.duration };
    let _scenario = vigil::world::load_with(&args.world, overrides)?;
    Err(CliError::Failed("the run command is not wired yet".into()))
}
