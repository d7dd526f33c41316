//! The `relay` command-line tool.

use clap::Parser;

/// The stack of the thread that does the work: deep inputs are refused by the parser's
/// limits long before this is reached; it is the second line of defence.
const WORK_STACK_BYTES: usize = 512 * 1024 * 1024;

fn main() {
    let cli = relay::cli::Cli::parse();
    let code = std::thread::Builder::new()
        .name("relay".into())
        .stack_size(WORK_STACK_BYTES)
        .spawn(move || relay::cli::main_with(cli))
        .map_or(1, |h| h.join().unwrap_or(101));
    std::process::exit(code);
}
