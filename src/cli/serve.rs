//! `pileseg serve`: the operator's click tool, a web page over a local HTTP API, on the
//! scenes of a dataset, depth PNGs, or a folder a sensor writes frames into. The first line
//! on stdout is `listening on http://HOST:PORT`; Ctrl+C stops it once the requests in hand
//! are answered (accepted objects are already on disk).

use super::Global;
use clap::{ArgGroup, Args};
use pileseg::data::CameraFile;
use pileseg::model::{FcnDol, Phases, Segmenter};
use pileseg::serve::{DepthOptions, ImageSource, ServeOptions, Server};
use pileseg::{Error, Result};
use std::io::Write;
use std::net::SocketAddr;
use std::path::PathBuf;

/// Arguments of `pileseg serve`.
#[derive(Args)]
#[command(group(ArgGroup::new("images").required(true).args(["data", "depth", "watch"])))]
pub struct ServeArgs {
    /// Weights (default: the shipped weights).
    #[arg(long)]
    model: Option<PathBuf>,
    /// A dataset folder: its scenes are the images.
    #[arg(long)]
    data: Option<PathBuf>,
    /// A depth PNG (repeatable), with the camera.json beside it when there is one.
    #[arg(long)]
    depth: Vec<PathBuf>,
    /// A folder a sensor writes depth PNGs into: the newest is shown as it arrives.
    #[arg(long)]
    watch: Option<PathBuf>,
    /// The address to listen on; port 0 picks a free port. Off loopback, --token is required.
    #[arg(long, default_value = pileseg::serve::DEFAULT_BIND)]
    bind: SocketAddr,
    /// A bearer token every API request must carry (`Authorization: Bearer TOKEN`; the page
    /// takes it as `/?token=TOKEN`).
    #[arg(long)]
    token: Option<String>,
    /// Where accepted objects are written, one folder per image (label PNG, masks, COCO JSON).
    #[arg(long, default_value = "pileseg-annotations")]
    out: PathBuf,
    /// A camera file for every image (default: the one beside each depth PNG).
    #[arg(long)]
    camera: Option<PathBuf>,
    /// Millimetres per depth PNG unit (default: the camera file's, else 1), also for the
    /// depth PNGs clients post.
    #[arg(long, value_parser = super::segment::parse_scale)]
    depth_scale_mm: Option<f64>,
    /// Mask probability threshold when a request gives none, in (0, 1).
    #[arg(long, default_value_t = pileseg::model::DEFAULT_THRESHOLD, value_parser = super::segment::parse_threshold)]
    threshold: f32,
    /// Sub-pixel phases of an input larger than the model's working size: 1 (the fastest
    /// click), 4, or auto (four when the input is at least 1.5x the working size).
    #[arg(long, default_value = "1")]
    phases: Phases,
    /// Worker threads answering requests (clicks are computed one at a time).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u16).range(1..=64))]
    workers: u16,
}

/// Usage errors clap cannot see: a non-loopback address without a token.
pub fn check(args: &ServeArgs) -> std::result::Result<(), String> {
    if pileseg::serve::needs_token(&args.bind) && args.token.is_none() {
        return Err(format!(
            "--bind {} is not a loopback address: give --token so that only your clients can use it",
            args.bind
        ));
    }
    if args.token.as_deref().is_some_and(|t| t.trim().is_empty() || t.contains(char::is_whitespace)) {
        return Err("--token must be non-empty, without spaces".into());
    }
    Ok(())
}

/// Runs `pileseg serve` until Ctrl+C.
pub fn run(_global: &Global, args: ServeArgs) -> Result<()> {
    let model = match &args.model {
        Some(path) => FcnDol::load(path)?,
        None => FcnDol::shipped(),
    };
    let segmenter = Segmenter::builder(model).threshold(args.threshold).phases(args.phases).build()?;
    for folder in [("--data", &args.data), ("--watch", &args.watch)] {
        if let (flag, Some(dir)) = folder {
            super::paths::outside("--out", &args.out, flag, dir)?;
        }
    }
    super::paths::not_in_scene("--out", &args.out.join("x"))?;
    let source = match (args.data, args.watch) {
        (Some(d), _) => ImageSource::Dataset(d),
        (None, Some(w)) => ImageSource::Watch(w),
        (None, None) => ImageSource::Depth(args.depth),
    };
    let camera = match &args.camera {
        Some(p) => Some((p.clone(), CameraFile::read(p)?)),
        None => None,
    };
    let options = ServeOptions {
        bind: args.bind,
        token: args.token,
        out: args.out,
        depth: DepthOptions { camera, depth_scale_mm: args.depth_scale_mm },
        workers: usize::from(args.workers),
    };
    let server = Server::start(segmenter, source, options)?;
    let mut stdout = std::io::stdout();
    writeln!(stdout, "listening on {}", server.url())
        .and_then(|()| stdout.flush())
        .map_err(|e| Error::io("stdout", e))?;
    let stopper = server.stopper();
    ctrlc::set_handler(move || stopper.stop())
        .map_err(|e| Error::invalid("serve", format!("cannot catch Ctrl+C: {e}")))?;
    server.wait();
    eprintln!("pileseg: stopped");
    Ok(())
}
