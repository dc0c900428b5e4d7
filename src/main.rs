//! The `vigil` command line.

use clap::Parser;

/// Formation control and cooperative surveillance of a moving target by
/// nonholonomic ground robots, simulated on Rapier.
#[derive(Parser, Debug)]
#[command(name = "vigil", version, about)]
struct Cli {}

fn main() {
    let _cli = Cli::parse();
    println!(
        "vigil {}: the run, check and plan commands arrive with the world-file release",
        env!("CARGO_PKG_VERSION")
    );
}
