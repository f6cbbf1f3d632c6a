//! Argument parsing and dispatch for the `pileseg` binary. One file per subcommand.
//!
//! Exit codes: 0 on success, 1 on a runtime error (one line naming the file and the
//! problem), 2 on a usage error (clap's own message).

mod dataset;
mod demo;
mod edges;
mod eval;
mod eval_model;
mod export;
mod forest;
mod generate;
mod info;
mod parse;
mod paths;
mod segment;
#[cfg(feature = "serve")]
mod serve;
mod setup;
mod stereo;
mod train;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

/// One-click segmentation of piled objects from depth maps.
#[derive(Parser)]
#[command(name = "pileseg", version, about)]
struct Cli {
    /// Worker threads (0 = RAYON_NUM_THREADS, else one per core).
    #[arg(long, global = true, default_value_t = 0, value_parser = parse::threads)]
    threads: usize,
    /// No progress bars.
    #[arg(long, global = true)]
    quiet: bool,
    /// Most MiB of freed tensor buffers kept for reuse (0: none; training is faster with
    /// the cache, see `tensor::recycle`).
    #[arg(long, global = true, default_value_t = (pileseg::tensor::recycle::DEFAULT_LIMIT >> 20) as u64,
          value_parser = clap::value_parser!(u64).range(0..=1 << 20))]
    tensor_cache_mib: u64,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the version, the enabled features and the thread count.
    Info,
    /// Generate a synthetic dataset of piles: scene folders and dataset.json.
    Generate(generate::GenerateArgs),
    /// Print the effective generator setup (defaults merged with a setup file) as JSON.
    Setup(setup::SetupArgs),
    /// Match a rectified stereo pair (semi-global matching) into a PFM disparity map.
    Stereo(stereo::StereoArgs),
    /// Train FCN-DOL on a dataset (phase contours, dual or mask).
    Train(train::TrainArgs),
    /// Segment the object clicked at X,Y of a depth map.
    Segment(segment::SegmentArgs),
    /// Generate a scene, click its most graspable object, segment it with the shipped weights.
    Demo(demo::DemoArgs),
    /// Score contour maps or instance proposals against ground truth.
    Eval(eval::EvalArgs),
    /// Check a dataset: every scene complete, readable and consistent, with a content hash.
    Dataset(dataset::DatasetArgs),
    /// Write the contour probability map of a depth map (a forest or network weights).
    Edges(edges::EdgesArgs),
    /// Train a structured edge forest (the contour baseline) on a dataset's depth maps.
    Forest(forest::ForestArgs),
    /// Export the network for other engines (ONNX).
    Export(export::ExportArgs),
    /// The operator's click tool: a web page over a local HTTP API (and CVAT / Label Studio endpoints).
    #[cfg(feature = "serve")]
    Serve(serve::ServeArgs),
}

/// Options every subcommand may read.
pub struct Global {
    /// Whether progress bars are off.
    pub quiet: bool,
}

/// Parses the arguments, runs the subcommand, and returns the process exit code.
pub fn run() -> i32 {
    let parsed = Cli::command().try_get_matches().and_then(|m| Cli::from_arg_matches(&m).map(|cli| (cli, m)));
    let (cli, matches) = match parsed {
        Ok(parsed) => parsed,
        Err(e) if e.use_stderr() => {
            eprintln!("{}", usage_line(&e));
            return 2;
        }
        Err(e) => {
            // --help and --version.
            let _ = e.print();
            return 0;
        }
    };
    #[cfg(feature = "serve")]
    if let Command::Serve(args) = &cli.command {
        if let Err(msg) = serve::check(args) {
            eprintln!("{}", usage_line(&Cli::command().error(clap::error::ErrorKind::ArgumentConflict, msg)));
            return 2;
        }
    }
    if let Err(e) = pileseg::parallel::init_threads(cli.threads) {
        eprintln!("pileseg: {e}");
        return 1;
    }
    pileseg::tensor::recycle::set_cache_limit((cli.tensor_cache_mib as usize) << 20);
    let global = Global { quiet: cli.quiet };
    let result = match cli.command {
        Command::Info => info::run(&global),
        Command::Generate(args) => generate::run(&args, &global),
        Command::Setup(args) => setup::run(&args, &global),
        Command::Stereo(args) => stereo::run(&args, &global),
        Command::Train(args) => train::run(&global, args),
        Command::Segment(args) => {
            let order = matches.subcommand_matches("segment").map(segment::click_order).unwrap_or_default();
            segment::run(&global, args, &order)
        }
        Command::Demo(args) => demo::run(&global, args),
        Command::Eval(args) => eval::run(args, &global),
        Command::Edges(args) => edges::run(&global, args),
        Command::Forest(args) => forest::run(&global, args),
        Command::Export(args) => export::run(&global, args),
        Command::Dataset(args) => dataset::run(&global, args),
        #[cfg(feature = "serve")]
        Command::Serve(args) => serve::run(&global, args),
    };
    match result {
        Ok(()) => 0,
        // A value a flag names that no parser could check alone (paths, combinations).
        Err(e @ pileseg::Error::InvalidInput { .. }) if is_usage(&e) => {
            eprintln!("pileseg: {e}");
            2
        }
        Err(e) => {
            eprintln!("pileseg: {e}");
            1
        }
    }
}

/// A usage error on one line: clap's message (its first paragraph, the lines joined) and
/// where to look, e.g. `pileseg: the following required arguments were not provided:
/// --num-disp <NUM_DISP> (see pileseg stereo --help)`.
fn usage_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let message: Vec<&str> = text.lines().map(str::trim).take_while(|l| !l.is_empty()).collect();
    let message = message.join(" ");
    let message = message.strip_prefix("error: ").unwrap_or(&message);
    // The subcommand named on the command line, for the pointer to its help.
    let sub = std::env::args().skip(1).find(|a| Command::has_subcommand(a));
    match sub {
        Some(sub) => format!("pileseg: {message} (see pileseg {sub} --help)"),
        None => format!("pileseg: {message} (see pileseg --help)"),
    }
}

/// Whether an error is about the command line itself: an invalid input named after a flag.
fn is_usage(e: &pileseg::Error) -> bool {
    matches!(e, pileseg::Error::InvalidInput { what, .. } if what.starts_with("--"))
}
