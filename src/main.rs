//! The `relay` command-line tool.

use clap::Parser;

fn main() {
    let cli = relay::cli::Cli::parse();
    std::process::exit(relay::cli::main_with(cli));
}
