//! `quatvo`: the command-line front end. `quatvo run SCENARIO` and
//! `quatvo validate SCENARIO` arrive with the closed-loop issue; until then
//! the binary only reports its version.

use clap::Parser;

/// quatvo: 3D velocity-obstacle guidance for fixed-wing UAVs.
#[derive(Parser)]
#[command(version, about)]
struct Cli {}

fn main() {
    let _ = Cli::parse();
    println!(
        "quatvo {}: the closed loop is not built yet",
        env!("CARGO_PKG_VERSION")
    );
}
