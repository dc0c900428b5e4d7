//! The `vigil` command line: parses flags and calls the library.
//!
//! Exit status: 0 success; 1 the run failed or an `[expect]` was not met;
//! 2 bad input (usage, an unreadable or invalid world).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use vigil::cli;

/// Formation control and cooperative surveillance of a moving target by
/// nonholonomic ground robots, simulated on Rapier.
#[derive(Parser, Debug)]
#[command(name = "vigil", version, about)]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a world and report its metrics.
    Run {
        /// The world file (TOML).
        world: PathBuf,
        /// Write trajectory.csv, summary.json, plot.svg and replay.html here.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Which plant integrates the agents.
        #[arg(long, value_enum, default_value_t = PlantArg::Physics)]
        plant: PlantArg,
        /// Replaces the world's seed.
        #[arg(long, value_name = "N")]
        seed: Option<u64>,
        /// Replaces the world's duration, s.
        #[arg(long, value_name = "S", allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Print the summary as JSON on stdout.
        #[arg(long)]
        json: bool,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
        /// Threads sharing each step's per-agent work, for teams of 512
        /// agents or more; the outputs are the same bits on any number
        /// [the cores available].
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
        threads: Option<u16>,
        /// Also write run.mcap (Foxglove's schemas, JSON, zstd chunks) in --out.
        #[arg(long, requires = "out")]
        mcap: bool,
    },
    /// Run a study: every point of its axes, on every core; resumable and
    /// shardable (`vigil sweep merge SHARD... --out DIR` joins shards).
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Sweep {
        #[command(subcommand)]
        merge: Option<SweepCommand>,
        /// The study file (TOML).
        #[arg(required = true)]
        study: Option<PathBuf>,
        /// Write runs.csv, aggregate.csv, study.json, plot.svg and timing.csv here.
        #[arg(long, value_name = "DIR", required = true)]
        out: Option<PathBuf>,
        /// Runs at once [the cores available].
        #[arg(long, value_name = "N")]
        jobs: Option<usize>,
        /// Run only shard K of N (runs whose index ≡ K mod N), into DIR/shard-K
        /// [from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT when set].
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Run only what DIR's journal does not hold yet.
        #[arg(long)]
        resume: bool,
        /// Stop at the first run that is not ok (exit 1).
        #[arg(long)]
        strict: bool,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
        /// Drive every run by this Python controller (module:callable, importable
        /// by PYTHON) instead of the world's law, on --jobs worker processes.
        #[arg(long, value_name = "MODULE:CALLABLE")]
        controller: Option<String>,
        /// The Python interpreter of --controller [$VIGIL_PYTHON, else python3].
        #[arg(long, value_name = "PYTHON", requires = "controller")]
        python: Option<PathBuf>,
    },
    /// Validate a world and print the resolved scenario.
    Check {
        world: PathBuf,
        /// Print the resolved scenario as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Size the sensor ring: naive, the paper's N and the exact N (over all of
    /// region I unless an operating point is given).
    Plan {
        /// Take sensor, speeds and ring from this world.
        world: Option<PathBuf>,
        /// Sensor field of view γ, degrees.
        #[arg(
            long,
            value_name = "G",
            allow_negative_numbers = true,
            required_unless_present = "world",
            conflicts_with = "world"
        )]
        fov_deg: Option<f64>,
        /// V_min, m/s.
        #[arg(
            long,
            value_name = "A",
            allow_negative_numbers = true,
            required_unless_present = "world",
            conflicts_with = "world"
        )]
        speed_min: Option<f64>,
        /// V_max, m/s.
        #[arg(
            long,
            value_name = "B",
            allow_negative_numbers = true,
            required_unless_present = "world",
            conflicts_with = "world"
        )]
        speed_max: Option<f64>,
        /// Sensor axis from the heading [90].
        #[arg(long, value_name = "Q", allow_negative_numbers = true, conflicts_with = "world")]
        axis_deg: Option<f64>,
        /// Size for one operating point: ring radius d (with --spin-deg-s and --target-speed).
        #[arg(
            long,
            value_name = "D",
            allow_negative_numbers = true,
            requires_all = ["spin_deg_s", "target_speed"],
            conflicts_with = "world"
        )]
        radius: Option<f64>,
        /// φ̇, the ring's spin, °/s (signed, counter-clockwise > 0).
        #[arg(long, value_name = "W", allow_negative_numbers = true, requires = "radius", conflicts_with = "world")]
        spin_deg_s: Option<f64>,
        /// V_t, the target's speed, m/s.
        #[arg(long, value_name = "V", allow_negative_numbers = true, requires = "radius", conflicts_with = "world")]
        target_speed: Option<f64>,
        /// Print the plan as JSON.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand, Debug)]
enum SweepCommand {
    /// Join the shards of a sweep into the files one sweep would write.
    Merge {
        /// The shards' folders (DIR/shard-*).
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Print nothing but errors.
        #[arg(long)]
        quiet: bool,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum PlantArg {
    Physics,
    Kinematic,
}

fn main() -> ExitCode {
    let args = match Args::try_parse() {
        Ok(args) => args,
        Err(e) => {
            // Usage errors (exit 2) and --help/--version (exit 0), with
            // whatever the user typed escaped.
            let text = e.render().to_string();
            if e.use_stderr() {
                vigil::cli::warn(text.trim_end());
                return ExitCode::from(2);
            }
            return match vigil::cli::emit(&text) {
                Ok(()) | Err(vigil::cli::CliError::OutputClosed) => ExitCode::SUCCESS,
                Err(e) => {
                    vigil::cli::warn(&format!("vigil: {e}"));
                    ExitCode::from(e.status())
                }
            };
        }
    };
    let result = match args.command {
        Command::Run { world, out, plant, seed, duration, json, quiet, threads, mcap } => {
            cli::run::run(&cli::run::RunArgs {
                world,
                out,
                kinematic: plant == PlantArg::Kinematic,
                seed,
                duration,
                json,
                quiet,
                threads: threads.map(usize::from),
                mcap,
            })
        }
        Command::Check { world, json } => cli::check::check(&world, json),
        Command::Sweep { merge: Some(SweepCommand::Merge { shards, out, quiet }), .. } => {
            cli::sweep::merge(&shards, &out, quiet)
        }
        Command::Sweep { merge: None, study, out, jobs, shard, resume, strict, quiet, controller, python } => {
            match (study, out) {
                (Some(study), Some(out)) => {
                    let controller =
                        controller.map(|spec| cli::sweep_workers::ControllerSpec::importable(spec, python));
                    cli::sweep::sweep(&cli::sweep::SweepArgs {
                        study,
                        out,
                        jobs,
                        shard,
                        resume,
                        quiet,
                        strict,
                        controller,
                    })
                }
                _ => Err(cli::CliError::Input("sweep needs a study file and --out DIR".into())),
            }
        }
        Command::Plan { world, fov_deg, speed_min, speed_max, axis_deg, radius, spin_deg_s, target_speed, json } => {
            let flags =
                cli::plan::PlanFlags { fov_deg, speed_min, speed_max, axis_deg, radius, spin_deg_s, target_speed };
            cli::plan::plan(world.as_deref(), &flags, json)
        }
    };
    match result {
        Ok(code) => code,
        Err(vigil::cli::CliError::OutputClosed) => ExitCode::SUCCESS,
        Err(vigil::cli::CliError::Interrupted { signal }) => {
            vigil::cli::warn(&format!("vigil: interrupted by signal {signal}; no outputs were written"));
            // End as the signal would have, so a calling shell loop stops too;
            // 128 + the signal if that cannot be done.
            let _ = signal_hook::low_level::emulate_default_handler(signal);
            ExitCode::from(u8::try_from(128 + signal).unwrap_or(1))
        }
        Err(e) => {
            vigil::cli::warn(&format!("vigil: {e}"));
            ExitCode::from(e.status())
        }
    }
}
