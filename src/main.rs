//! The `pileseg` command line. See `pileseg --help`.

mod cli;

fn main() {
    std::process::exit(cli::run());
}
